%YAML:1.0
---
# F, RBAC],
        [LSHO, LU°¾]T































































-
# F, RBAC],
       %YAML

 
 [RT [RHEE, RMTy:OE]]
