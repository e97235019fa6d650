%YAML:1.0
---
# The CMU Graphics Lab 41-marker full-body set (as in data/takes/07_01.c3d, labels without the
# "liu:" prefix), with the bones the renderer draws and the motion analyzer measures.
markers: [LFHD, RFHD, LBHD, RBHD, C7, T10, CLAV, STRN, RBAC,
          LSHO, LUPA, LELB, LFRM, LWRA, LWRB, LFIN,
          RSHO, RUPA, RELB, RFRM, RWRA, RWRB, RFIN,
          LFWT, RFWT, LBWT, RBWT,
          LTHI, LKNE, LSHN, LANK, LHEE, LTOE, LMT5,
          RTHI, RKNE, RSHN, RANK, RHEE, RTOE, RMT5]
bones: [[LFHD, RFHD], [RFHD, RBHD], [RBHD, LBHD], [LBHD, LFHD],
        [C7, T10], [CLAV, STRN], [C7, LSHO], [C7, RSHO], [CLAV, LSHO], [CLAV, RSHO], [T10, RBAC],
        [LSHO, LUPA], [LUPA, LELB], [LELB, LFRM], [LFRM, LWRA], [LFRM, LWRB], [LWRA, LWRB],
        [LWRB, LFIN],
        [RSHO, RUPA], [RUPA, RELB], [RELB, RFRM], [RFRM, RWRA], [RFRM, RWRB], [RWRA, RWRB],
        [RWRB, RFIN],
        [LFWT, RFWT], [RFWT, RBWT], [RBWT, LBWT], [LBWT, LFWT], [T10, LBWT], [T10, RBWT],
        [STRN, LFWT], [STRN, RFWT],
        [LFWT, LTHI], [LTHI, LKNE], [LKNE, LSHN], [LSHN, LANK], [LANK, LHEE], [LHEE, LMT5],
        [LMT5, LTOE], [LHEE, LTOE],
        [RFWT, RTHI], [RTHI, RKNE], [RKNE, RSHN], [RSHN, RANK], [RANK, RHEE], [RHEE, RMT5],
        [RMT5, RTOE], [RHEE, RTOE]]
