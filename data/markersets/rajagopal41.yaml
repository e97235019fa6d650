%YAML:1.0
---
# The 41 markers of the OpenSim walk data/takes/markers_walk.trc (Rajagopal et al. 2016 model
# data), with bones along each segment (written here: the take has none), for the renderer,
# the motion analyzer and the labeller. The shank and thigh markers are clusters ~5 cm apart.
markers: [R.Shoulder, L.Shoulder, R.Clavicle, L.Clavicle, R.Biceps, R.Elbow, R.Forearm, R.Wrist,
          L.Biceps, L.Elbow, L.Forearm, L.Wrist, R.ASIS, L.ASIS, R.PSIS, S2, L.PSIS,
          R.TH1, R.TH2, R.TH3, R.Knee, R.SH1, R.SH2, R.SH3, R.SH4, R.Ankle, R.Heel, R.MT5, R.Toe,
          L.TH1, L.TH2, L.TH3, L.TH4, L.Knee, L.SH1, L.SH2, L.SH3, L.Ankle, L.Heel, L.MT5, L.Toe]
bones: [[R.Shoulder, L.Shoulder], [R.Clavicle, L.Clavicle], [R.Shoulder, R.Clavicle], [L.Shoulder, L.Clavicle],
        [R.Shoulder, R.Biceps], [R.Biceps, R.Elbow], [R.Elbow, R.Forearm], [R.Forearm, R.Wrist],
        [L.Shoulder, L.Biceps], [L.Biceps, L.Elbow], [L.Elbow, L.Forearm], [L.Forearm, L.Wrist],
        [R.ASIS, L.ASIS], [R.ASIS, R.PSIS], [L.ASIS, L.PSIS], [R.PSIS, S2], [S2, L.PSIS],
        [R.ASIS, R.TH1], [R.TH1, R.TH2], [R.TH2, R.TH3], [R.TH3, R.Knee], [R.Knee, R.SH1],
        [R.SH1, R.SH2], [R.SH2, R.SH3], [R.SH3, R.SH4], [R.SH4, R.Ankle], [R.Ankle, R.Heel],
        [R.Heel, R.MT5], [R.MT5, R.Toe], [R.Heel, R.Toe],
        [L.ASIS, L.TH1], [L.TH1, L.TH2], [L.TH2, L.TH3], [L.TH3, L.TH4], [L.TH4, L.Knee], [L.Knee, L.SH1],
        [L.SH1, L.SH2], [L.SH2, L.SH3], [L.SH3, L.Ankle], [L.Ankle, L.Heel],
        [L.Heel, L.MT5], [L.MT5, L.Toe], [L.Heel, L.Toe]]
