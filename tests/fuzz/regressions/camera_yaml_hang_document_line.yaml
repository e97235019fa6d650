%YAML:1.0
---zimage_width%YAML:1.0
,---
iímagžigase_žh_ÿÿpencvÿa