// Server-side labelling by reprojection: the 3D tracks carry every marker's identity back to each
// camera's 2D points, so that a camera whose 2D tracker swapped two labels (crowded markers two
// pixels apart, crossing limbs) or lost one cannot corrupt the 3D marker.
//
// Per group, for every marker with a live 3D track (measured within `max_coast_groups`), its
// constant-velocity prediction is projected into each camera; each camera's points (labelled
// or not) are then assigned to the predicted markers by ascending pixel distance within
// `gate_px`, one point per marker and one marker per point. A merged blob (two markers whose
// images touch) has a centroid between them, off by up to a marker radius: it is given to
// neither marker alone when the camera's tracker reported it merged (protocol::kMerged), when two
// predictions fall within the blob's radius (+ `merge_margin_px`) of it (unless it is one
// marker's size and one is nearer by `alone_margin_px`), or when its area exceeds
// `merge_area_ratio` times the area the marker should have at its predicted depth in that camera.
// That expected area comes from the marker's physical size, learnt from the blobs it was given
// (the disc inside the blob, its area x (depth / focal length)^2, is the same in every camera for
// a sphere; the blob reaches blob_edge_px past it: the trimmed mean of its first samples, then a
// slow average of the clean ones). A blob that two or more predictions fell
// on (and not larger than they are together) is kept as a MergedBlob of them (merged_blobs.h: it
// still measures where they are together). Markers without a live track keep the client's labels
// (as initialized by the user or the synthetic truth) on the points no track claimed. After
// triangulation, Update() feeds the results back into the tracks.
//
// Files: marker_labeller.cc (labelling by the live tracks, Validate, Update), _reacquire.cc (lost
// markers), _new_markers.cc (markers never measured, named by a client), _bone_naming.cc (named
// by no client), _merged_support.cc (merged blobs confirming a marker), _swaps.cc (two markers
// measured on each other's blobs, ExchangeSwapped, ExchangeMirroredTwins).
// Units: pixels (distorted image), metres; groups are counted by sequence number.
// Threading: bound to one thread (the pipeline). Failure: none; a marker no camera confirms
// simply coasts and then falls back to the clients' labels.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "common/camera/camera.h"
#include "common/markers/marker_set.h"
#include "server/frame3d.h"
#include "server/frame_synchronizer.h"
#include "server/reconstruction/merged_blobs.h"
#include "server/reconstruction/pair_triangulations.h"

namespace mocap {

struct MarkerLabellerOptions {
  // A point farther than this from a prediction is not that marker. Constant velocity at 120 Hz
  // predicts a walking actor's markers within ~0.2 px here; 2.5 px leaves room for 0.2 px noise
  // on the velocity, a sprinting foot and 30 Hz cameras, and keeps neighbours 3 px away out.
  double gate_px = 2.5;
  // Two predictions within the blob's radius (sqrt(area / pi)) + this: a merged blob. The blob's
  // radius already covers its anti-aliased edge; with 1.0 px a neighbour hidden in that camera
  // (dropout) still counted as merged into the blob 2.3 px away: the noisy demo with 20% dropout
  // lost 604 samples with 1.0, 531 with 0.3 (RMS 3.733 -> 3.707 mm; noise-free 0.487 -> 0.491).
  double merge_margin_px = 0.3;
  // Two predictions on a blob whose area is one marker's (and that the client did not call
  // merged, and no marker not live could be in): the blob is the nearer's alone when the other
  // is at least this much farther. The other is hidden in that camera; were both there, the
  // blob would be merged-sized, its centroid between them. CMU walk, 0.2 px noise and 20%
  // dropout, lost samples seen apart (export): off 24, 1.0 px 20, 0.7 px 14, 0.5 px 9 but one
  // invented (LWRB on its neighbour's blob). 0: off.
  double alone_margin_px = 0.7;
  double merge_area_ratio = 1.45;  // blob area / the marker's blob above this: a merged blob
  // A thresholded blob covers every pixel its disc's anti-aliased edge lifts above the threshold:
  // its area is pi (r + edge)^2, not pi r^2, for a disc of radius r px. The synthetic studio's
  // lone 25 mm markers (r = 0.8-1.3 px, 7083 blobs) fit edge = 0.46-0.50 px at every r. With
  // the area taken as pi r^2, a marker learnt near a camera (r = 1.3 px, 9 px blobs) looked
  // merged far from another (r = 0.8 px, 5 px blobs: 1.47 times the area at that depth).
  // With this model, lone blobs there are below 1.38 times their expected area in 99.9% (max
  // 1.44), and blobs of two markers 1 px apart above 1.42 in 90%: merge_area_ratio 1.45 (1.5
  // let a merged LMT5 pull it 20 mm in the noise-free demo: RMS 0.512 mm against 0.471).
  double blob_edge_px = 0.5;
  double merge_area_ratio_any_marker = 2.2;  // before a marker's own size is known
  // A merged blob is kept (MergedBlob) only when larger than this times its largest member's
  // expected area: smaller, one member is hidden in that camera, not merged into it.
  double merged_min_area_ratio = 1.15;
  int max_coast_groups = 5;    // a track predicts this many groups past its last measurement
  int min_views_to_start = 2;  // inlier views needed to start a track
  int min_views_to_name = 3;   // a marker named by one camera: cameras that must agree
  // ... or two (clean points both) that put it at the distances it keeps from this many rigid
  // partners, all of them (RigidSupport): known only where a first pass learnt them, as for
  // a lost marker found again in two views. With name_on_client_merged, over 34 recordings of
  // the CMU walk (8 draws of 0.2 px noise x {10%, 20% dropout, 20% and 5% wrong points,
  // auto-labelled}, and two noise-free): lost samples seen apart 448 -> 411, invented (7) and
  // swaps (3) the same. 0: never.
  int two_view_naming_support = 2;
  // The other cameras' points that may be a marker one camera names (MatchAcrossCameras): the
  // unlabelled ones, and, with this, the ones their client flagged merged (two of its 2D
  // tracks on the blob), unless their area is two markers' (DropMergedLooking). The client's
  // second track is most often one whose marker is hidden there and whose search found this
  // blob: the CMU walk's LBHD, named by one client in the take's first 24 frames, was lost
  // while another camera saw it apart on a blob flagged merged (RBHD's track on it, RBHD
  // hidden). Its area is judged against the marker's own size once a first pass learnt it
  // (MatchAcrossCameras): against any marker's, a 3-camera noise-free run named LBHD 11.9 mm
  // off on a blob LFHD and LBHD merged into (393 lost samples seen apart over the 34, not 411).
  bool name_on_client_merged = true;
  // Re-acquisition of a lost marker: unclaimed points of two cameras that triangulate within
  // reacquire_inlier_px, within a radius of its last position growing with the time lost, not on
  // a live marker; the pair that the most other cameras confirm (then the nearest) wins.
  double reacquire_radius_m = 0.03;
  double reacquire_growth_m_per_group = 0.04;  // 4.8 m/s at 120 Hz: a foot in swing
  double max_reacquire_radius_m = 0.6;
  int max_extrapolation_groups = 30;  // the last velocity carries it this far at most
  double reacquire_inlier_px = 1.0;
  // Markers given on one blob (LabelNewMarkers) are told apart only when the best assignment of
  // found points to given pixels misses by this much less in all than the next best.
  double given_order_margin_px = 1.0;
  double given_fit_px = 1.0;  // and each point projects this near its marker's given pixel
  // ... and there are at most this many: every assignment is tried (n!), and more on one blob
  // is an untrusted client's doing.
  int max_given_on_one_blob = 5;
  double min_marker_separation_m = 0.012;  // closer to a live marker than this: that marker
  // A lost marker is not searched for on a point a client labelled as another marker that
  // nothing places (Unplaced): most likely that marker's own blob, seen apart by too few
  // cameras to be triangulated. In the OpenSim walk, R.PSIS was found again 64 mm off on its
  // own blob in cam1, L.PSIS's in cam3 and S2's in cam4 (3 views, 0.24 px) and followed there
  // for 70 groups (labelled noise-free: 8.1 mm RMS, 5 swaps; with this 0.50 mm, 0 swaps). Any
  // marker not live instead cost the 3-camera demo 7 samples: a client's 2D tracker had put
  // RFIN's label on RWRB's blob while both were lost.
  bool respect_client_labels_of_unplaced = true;
  // A live track that claimed the clean points of fewer than 2 cameras (and is in no merged
  // blob) is searched for like a lost one from its last measurement, keeping what it claimed
  // if nothing is found: a measurement a hand's blob pulled 21 mm off (2 views, the blob not
  // quite large enough to look merged) had sent LFWT's prediction 36-95 mm astray for the 5
  // groups it coasted, while 2-3 other cameras saw it apart (CMU walk, 0.2 px noise).
  bool search_starved = true;
  // ... unless the blobs it left only for looking large (LooksMerged: no other prediction on
  // them, not flagged merged, no marker that is not live could be in them), within
  // large_blob_max_offset_px of its prediction, make up 2 cameras with at least one it claimed
  // clean: then it takes them. (Large blobs alone may all be other markers' merged blobs on a
  // wrong prediction: LBHD was placed 66 mm off on two, with wrong points, seed 11.)
  double large_blob_max_offset_px = 0.5;
  // A live track that claimed the clean points of exactly 2 cameras, one more than
  // two_view_recheck_px from its prediction and the other within two_view_recheck_near_px of
  // it, is searched for the same way when it has min_rigid_support live rigid partners (as a
  // lost marker found again in two views must fit them): if nothing is found, it keeps only the
  // nearer point and is not measured in this group. Two views cannot refuse each other's point:
  // in the CMU walk (0.2 px noise, 20% dropout, seed 31) RWRB took a neighbour's blob 1.57 px
  // off in one camera (its own 0.13 px off in the other) and was measured 29.7 mm off. Both far
  // means the prediction is off: searching then too (near 1.0 px, or no bound) put LMT5 on
  // LTOE's blobs at seed 31 (74 samples with 10% dropout, 13.3 mm RMS with 20%). A lone marker (no
  // rigid partner) keeps both: nothing could confirm two views again. Over 22 recordings (5 draws),
  // against off: invented 8 -> 5, lost samples seen apart 289 -> 282, swaps 6 the same; far 0.8-1.3
  // px alike, 1.6 px misses RWRB; near 0.5 px 287 lost, 0.7 px 288. The 2-camera default rig
  // (opposite, 0.2 px, 120 frames) loses 9 more samples seen apart of 3455 (424 -> 433). 0: off.
  double two_view_recheck_px = 1.0;
  double two_view_recheck_near_px = 0.3;
  // ... and, from every live marker it has so far moved rigidly with (the mean absolute deviation
  // of the distance between the two at most rigid_max_deviation_m over at least rigid_min_frames
  // groups: the same limb), at that mean distance +- (rigid_tolerance_m + 2 deviations).
  // Two cameras alone can agree on a wrong pair of blobs (along the epipolar line), and a point
  // far out in the search radius (fit > far_fit) may be another lost marker's: either needs
  // min_rigid_support such partners to confirm it (one distance alone only puts it on a
  // sphere); both together are refused.
  int rigid_min_frames = 30;
  double rigid_max_deviation_m = 0.008;
  double rigid_tolerance_m = 0.012;
  // Not for a track whose velocity is not known yet (Track::velocity_known): where it could be
  // is only a sphere then. Without this, the OpenSim walk at 1280x960 lost its right foot from
  // the second group on: 40 mm a group, static predictions, 0.04 m of growth per group.
  // A hypothesis beyond far_fit is refused too where another marker searched for fits two of
  // its points better (AnotherLostMarkerFitsBetter), even if that marker's own hypothesis there
  // was refused: in the CMU walk (0.2 px noise, 20% dropout, seed 31) LTOE, lost since the take's
  // glitch, was found again at fit 0.69 in three views on LMT5's blobs (60.8 mm off), where LMT5
  // fitted two of them at 0.48 (refused for two views beyond two_view_far_fit). Over 22
  // recordings (5 draws): swaps 6 -> 4 (both of seed 31's), lost samples seen apart 282 -> 280.
  double far_fit = 0.5;
  bool far_needs_best_fit = true;
  // Hypotheses whose fits differ by at most 0.05 are as near, and the one with more views wins,
  // unless their distances from where the marker could be differ by more than this: for a
  // marker lost long, 0.05 of its search radius is tens of mm. In the CMU walk (auto-labelled,
  // 0.2 px, 20% dropout, seed 31) LTOE, lost for 14 frames (0.59 m), took three views of LMT5's
  // blobs 25 mm farther than two of its own (fit 0.19 against 0.15): 63 mm off, a swap. 3-20 mm
  // mend it and change nothing else in 44 recordings (two sets of 22).
  double same_distance_m = 0.01;
  int min_rigid_support = 2;
  // Two views are refused beyond this fit whatever their support: a pair of blobs 30 mm off the
  // path of a wrist measured one group before (fit 0.43, 10 rigid partners at the right distances,
  // the offset across them) gave RWRB a 29 mm sample no camera drew (CMU walk, 0.2 px noise, 20%
  // dropout, seed 11). 0.35 refused it and changed no lost sample seen apart in 14 recordings.
  double two_view_far_fit = 0.35;
  // The marker set's bones count from the first groups on, with a tolerance of their own (a
  // bone between joint markers stretches a little as the joint turns). 15 mm let LMT5, lost in
  // the CMU walk's LTOE glitch, be found again on the blobs of an LTOE not named yet (auto-label,
  // 2 runs of 5): LHEE-LMT5 changed by 18.3 mm against 15 + 2 x 2.8. 12 mm stops it (by a thin
  // margin: 17.6 mm); 11 mm already costs the 3-camera demo (0.66 -> 0.70 mm), 10 mm breaks it.
  int bone_min_frames = 3;
  double bone_tolerance_m = 0.012;
  double bone_max_deviation_m = 0.01;  // a bone that varies more is not used
  // A bone or rigid pair (as PairFits knows it) whose distance changed by more than this since
  // it was last measured, at most 2 groups before, is broken too: one of the two took another
  // marker's blobs. The tolerance around the pair's mean cannot see it where noisy measurements
  // widened it: in the CMU walk (0.2 px noise, 20% dropout, seed 31) LTOE, found again with a
  // neighbour's velocity, took LMT5's blobs while LMT5 was lost (LHEE-LTOE fell by ~26 mm in 2
  // groups, to the length of LHEE-LMT5, within the bone's 218 +- 26 mm): swapped for 250
  // frames, 13.3 mm RMS, 3 swaps. 25 mm: 3.8 mm, 1 swap (one sample, at frame 45), and no other
  // of 22 recordings (5 draws) changed; 18 mm mends it too but loses 19 more samples seen apart
  // over the 22, 15 mm 161; 35 mm misses it. 0: off.
  double max_pair_step_m = 0.025;
  // ExchangeSwapped: two markers measured at most swap_max_distance_m apart are exchanged when
  // each, put where the other was measured, is at least swap_min_gain_m nearer in all to the
  // distances it always had from its rigid partners (bones included), and breaks none. In the
  // CMU walk (auto-labelled, 0.2 px noise, 20% dropout, seed 61) LTOE and LMT5 merge in every
  // camera for five frames (the take's LTOE glitch, 10 mm apart), and LMT5's track came out of
  // it on LTOE's blobs, LTOE found again on LMT5's: swapped in the first labelling pass from
  // frame 33 on. That pass's distances then refused the right LMT5 in the second (LHEE-LMT5
  // learnt as 222 mm, LHEE-LTOE's length; it is 192): 13.5 mm RMS, 4 swaps. Exchanged (gains
  // 29.8 and 10.4 mm, LHEE their one partner known by then): 3.761 mm, 1 swap (1 sample); no
  // other of 34 recordings changed, with 5 or 10 mm alike (15 mm misses it). 0: off.
  double swap_min_gain_m = 0.005;
  double swap_max_distance_m = 0.15;
  // ExchangeMirroredTwins: twins are two markers with bones to the same partners whose mirror
  // images (SetMirrors) have bones to those partners' images (LTOE and LMT5 off LHEE, RTOE and
  // RMT5 off RHEE). When both twins and a partner are measured and the twins' distances from it
  // fit their images' bones (known from rigid_min_frames groups, varying no more than
  // bone_max_deviation_m) better exchanged, by twin_swap_min_gain_m in all, each exchanged
  // distance within the bone's tolerance, in twin_swap_groups measured groups in a row, their
  // measurements are exchanged (as ExchangeSwapped's): one was named on the other's blobs.
  // Not while the images, checked against these, look exchanged too: either side could be the
  // exchanged one (so it acts where one side's bones are not known yet, or were learnt before
  // it changed). Not for twins farther apart than swap_max_distance_m: LELB and LWRB off LFRM
  // fit RELB and RWRB exchanged (the set places the forearm markers asymmetrically). In the
  // CMU walk (auto-labelled, 0.2 px noise, 20% dropout, seeds 121 and 141) LMT5 followed the
  // take's LTOE glitch onto LTOE's blobs and LTOE was named on LMT5's, and the second pass,
  // knowing the first's distances, named them exchanged for the whole take: 13.70 mm RMS, 4
  // swaps. Exchanged in the first pass (frames 51 and 75): 3.78 and 3.76 mm, 0 swaps (seed 201
  // alike, at frame 50); in the 63 other recordings of the walk it never acts. Exchanging their
  // tracks and learnt distances too changed nothing. 0: off.
  double twin_swap_min_gain_m = 0.02;
  int twin_swap_groups = 3;
  // A lost marker is not found again where its twin, lost too, would fit their shared live
  // partner better, by this in all: the bones' lengths known (bone_min_frames groups, varying no
  // more than bone_max_deviation_m). Seed 241 of the CMU walk (0.2 px noise, 10% dropout): in
  // the export's first pass LMT5, lost in the recorded LTOE glitch, was found again on LTOE's
  // blobs (LTOE lost too), 216 mm from LHEE where LMT5-LHEE was 197 mm (within its 19.8 mm
  // tolerance) and LTOE-LHEE 223 mm, and stayed there: 9.59 mm RMS, 278 lost samples seen apart.
  // With 10 mm: 3.38 mm and 4; no other of 82 recordings changed. 0: off.
  double twin_reacquire_gain_m = 0.01;
  // Measured vs predicted, one group on (Validate). Real takes jitter: the CMU walk has markers
  // accelerating 10-30 mm per frame squared for a frame or two (and a 84 mm glitch of LTOE).
  double max_jump_m = 0.05;
  // A marker's first measurement (never measured before) from 3 or more cameras whose
  // reprojection error says more noise than first_max_noise_ratio times the group's typical
  // marker (both as a centroid's noise: TypicalCentroidNoisePx), and more than
  // first_min_noise_px, is refused (Validate): three cameras' blobs of different markers can
  // meet within the inlier bound by chance, most of all in the first group, where every marker
  // is new and no track tells them apart. In the CMU walk (auto-labelled, 0.2 px, 20% dropout)
  // labelled live, frame 0 named LWRB 681 mm off (seed 291), CLAV 245 mm off (seed 31) and RFHD
  // 223 mm off (seed 201), each from three views at 2.5-2.9 times the group's typical noise
  // (0.25-0.34 px). Of 1719 first measurements within 25 mm of their marker in those 32 takes,
  // 38 were above 2.5 times, all but one 5-17 mm off (merged blobs). Noise-free (typical
  // 0.03-0.04 px), merged blobs put first measurements at 0.3-0.5 px (2-5 mm off; the floor
  // keeps them), CLAV and LSHO at frame 0 at 0.8-0.9 px (7.9 mm off). 0: off.
  double first_max_noise_ratio = 2.5;
  double first_min_noise_px = 0.5;
  // The weight of the newest velocity measurement (Update): with noise (the running median
  // reprojection error of markers seen by 3+ cameras above noisy_rms_px), less of it. Noise-free
  // takes measure that median at 0.01-0.03 px, 0.2 px noise at 0.19-0.21 px. With 0.7 for both,
  // over 34 recordings of the CMU walk with 0.2 px noise (seeds 1-71) lost samples seen apart
  // 299, invented 7; with 0.5 254 and 2 (0.6: 275, 0.55: 264, 0.45: 267 and 5, 0.4: 316 with 9
  // swaps), and over 16 recordings of other seeds (81-151) 510 and 20 with 17 swaps against 371
  // and 16 with 10. Noise-free, 0.5 lags the feet: the 1280x960 demo lost 3 samples seen apart.
  double velocity_smoothing = 0.7;
  double noisy_velocity_smoothing = 0.5;
  double noisy_rms_px = 0.1;
  double start_velocity_radius_m = 0.25;  // a new track takes its nearest neighbour's velocity
  // A marker never measured that one camera names may be confirmed by the other cameras'
  // merged blobs (CentresInMergedBlobs): where it is in a blob it merged into with live markers
  // is known to about twice a centroid's noise. Such a camera counts towards
  // min_views_to_name; only clean points are ever triangulated. (Counting them for a lost
  // marker found again in two cameras, as a third view, was tried: one wrong head marker
  // 14.5 mm off in the noise-free demo, no gain with noise.)
  bool merged_support = true;
  double merged_support_inlier_px = 1.5;
  // A blob the client flags merged (two of its 2D tracks on it) that one live marker alone falls
  // on is that marker's, unless a marker not live here could be in it too (never measured, or
  // lost within its reacquisition radius). The client's second track is most often one whose
  // marker is hidden in that camera and whose search found its neighbour's blob. One that no
  // live marker falls on is left to the lost markers' search (Reacquire), which takes it only
  // when it is no larger than merged_min_area_ratio times the marker's blob: LFHD, lost at the
  // end of the CMU walk, was apart in cam3 on such a blob (area 4) and in cam2.
  bool client_merged_needs_lost_marker = true;
  // A marker no camera names (the naming camera never sees it apart: LFHD and LBHD lie within
  // 2.5 px of each other in cam0 all through the CMU walk) is named from the marker set's bones
  // (NameByBones): an "orphan" (unclaimed clean points of min_views_to_name cameras that
  // triangulate to one point, on no live marker and not where a lost one may be) within
  // max_bone_length_m of each of the marker's live bone partners, nearer to them on average than
  // any other orphan is and than the orphan is to any other unnamed marker's partners, both by
  // name_by_bones_margin_m, in name_by_bones_groups decisions in a row (a gap of up to
  // max_coast_groups groups without a decision is allowed; the orphan must not jump).
  // Orphans that share two 2D points are ghosts but one (ExclusiveOrphans), and a marker that
  // has decided leaves the others its orphan (elimination). With those, on 4 recorded auto-label
  // runs of the CMU walk: 10 groups lost 145-237 samples seen apart, 6 groups 121-201, 4
  // groups 101-178 (noise-free RMS 0.52-0.57 mm against 0.50-0.52), and 3 groups swapped LTOE
  // and LMT5 for 60 frames (costed by their mirrored bones, the weakest test). 6 keeps a margin.
  // A marker lost for longer than max_extrapolation_groups (Unplaced: Reacquire's search
  // radius no longer follows it) is named again the same way, by the lengths it learnt of its
  // bones (KnownBone) to the live partners it learnt one to, where the orphan fits them within
  // bone_tolerance_m; having learnt none, as a new marker. In the CMU walk's auto-labelled live
  // runs (0.2 px, 20% dropout) LTOE, lost in the take's glitch with one partner known (seed
  // 261), and LBHD, measured in 2 groups (seed 221), were lost for the rest of the take: over
  // 32 draws, single pass, lost samples seen apart 4816 -> 4138, nothing else worse. By mean
  // distances instead of learnt lengths seed 161 named LTOE on LMT5's blobs (6 swaps).
  bool name_by_bones = true;
  // Where a first pass learnt the rigid distances (a primed pass, or the backward one): a marker
  // nothing places (Unplaced: not measured yet, or lost for longer than
  // max_extrapolation_groups; a marker lost for less is Reacquire's) that no camera's labels
  // place is named on the one unclaimed point (unlabelled, flagged merged or named so by its
  // client; no larger than merged_min_area_ratio times the marker's own blob: two views of
  // merged blobs put a 3-camera run's LSHO 12.7 mm off) of two or more cameras, on no live marker,
  // at its distances from its this many nearest live rigid partners (the same segment: the
  // walk's head markers for LBHD; farther ones, CLAV, drift by more than their tolerance as the
  // head turns). Two such points, or one two markers could be, name nothing. Aimed at the CMU
  // walk's LBHD: merged with LFHD or RFHD in most cameras for the take's first 30 frames, its
  // clients lose it, and it waited for name_by_bones' 6 decisions in a row on points of 3 clean
  // views. Over the 34 recordings (see two_view_naming_support): lost samples seen apart
  // 411 -> 360, invented (7), swaps (3) and the largest errors the same; 3-camera noise-free
  // (scripts/demo --cameras 3 --frames 120) 82 -> 28, RMS 0.530 -> 0.527 mm. Also naming lost
  // markers Reacquire did not find: 348 / 352 / 357 with 2 / 3 / 4 partners, but a lost marker
  // then takes a coasting one's blobs where Reacquire refused them (FarBestFitTest). 0: never.
  int rigid_naming_support = 3;
  double max_bone_length_m = 0.5;
  double name_by_bones_margin_m = 0.02;
  int name_by_bones_groups = 6;
  // A marker named from its bones on an orphan while a live marker is where it should be: the
  // live marker was named on its blobs. When the live one (within max_bone_length_m of the
  // orphan) is nearer the named marker's live bone partners, and the orphan nearer the live
  // one's, by name_exchange_min_gain_m in all (mean distances, each leaving the other out), the
  // live track takes the name, and the orphan is the live marker. In the CMU walk (auto-labelled,
  // 0.2 px noise, 20% dropout, seeds 161 and 171) LBHD was named from its bones on C7's blobs
  // (C7's own partners not live yet), and RBHD's blobs were named C7 by the naming camera: each
  // head marker and C7 exchanged for the whole take (32.9 and 25.5 mm RMS). The walk's C7 and
  // head markers, right, are 0.31 m from the others' partners and 0.45 m exchanged. 0: off.
  double name_exchange_min_gain_m = 0.05;
  // The orphans a marker so named was given in the groups before are its earlier measurements
  // (earlier(): exports fill them in) when clean: seen apart by min_views_to_name cameras, with
  // a reprojection error within earlier_max_rms_ratio times the typical marker's (a running
  // median of the groups' markers seen by 3 or more cameras). Orphans of two markers merged in
  // most cameras (LTOE and LMT5 after the CMU walk's glitch) are 7-17 mm off at 0.3-0.8 px,
  // where clean ones are 0.02-0.04 px noise-free; below earlier_min_rms_px any orphan is clean.
  double earlier_max_rms_ratio = 3;
  double earlier_min_rms_px = 0.1;
  // The marker set's pose (MarkerSet::pose_m: the actor in one static pose) gives the bones'
  // lengths before any group: an unnamed marker whose live partners' bones are all in it is
  // costed by how far the orphan's distances to them are from those lengths (mean absolute
  // difference), with a margin of name_by_length_margin_m, and compared with markers costed
  // the same way. Skin markers over joints stretch their bones as the actor moves (LFWT-LTHI
  // varies by 14 mm in the CMU walk), so a length only says which orphan fits better.
  // Off: in 1 of 2 replays of the CMU walk with 0.2 px noise and 20% dropout (auto-label, the
  // pose of the take's last frame), LTOE and LMT5 were swapped for 30 frames from frame 14
  // (RMS 13.1 mm): the heel's prediction is noisy, the toe and metatarsal 56 mm apart, and a
  // name's orphans may switch from one to the other within the 50 mm a group allows.
  bool name_by_pose = false;
  double name_by_length_margin_m = 0.01;
  // Without a pose, two such markers with the same live partners (LTOE and LMT5, both off
  // LHEE, when neither is named) are the same distance from any orphan on average. Their
  // mirrored bones can tell them apart (RHEE-RTOE 220 mm, RHEE-RMT5 183 mm in the CMU walk):
  // when every live partner's bone has a mirror image (SetMirrors; a marker with no
  // counterpart counts as its own) measured in rigid_min_frames groups and varying no more than
  // bone_max_deviation_m, each twin is costed by those lengths as above. Only twins: the CMU
  // set places markers asymmetrically on purpose (LFWT-LTHI 347 mm, RFWT-RTHI 213 mm; the head
  // 131 and 169 mm), so a mirrored length is no measure of one marker on its own; between twins
  // it only has to say which fits better (the feet's bones differ by 3-18 mm).
  bool name_by_mirror = true;
  // Two markers costed by their mean distances to different partners are no measure of each
  // other: where both are nearest the same orphan, the one nearer its own partners would take
  // it. In the CMU walk (auto-labelled, 0.2 px, 20% dropout, seed 261) LANK (off LSHN) and LHEE
  // (off LTOE and LMT5) were both unnamed: the ankle is nearer the toe markers than the heel
  // is, so LHEE took the ankle's orphan, LANK by elimination the heel's, exchanged for the whole
  // take (19.1 mm RMS). Such contested markers are costed by their mirrored bones instead (known
  // from bone_min_frames groups, varying no more than bone_max_deviation_m: the right foot's
  // from the take's first groups) where each then fits an orphan within mirror_contest_fit_m,
  // and not the same one. Within that fit the CMU set's asymmetric placements (the thighs' 150
  // mm) cannot pass for a fit. Where a mirrored length is not known yet (the right foot not
  // named either), such markers name nothing for up to mirror_contest_wait_groups groups, then
  // fall back to their distances, as markers with no mirror image (C7, STRN) do at once.
  // Over 82 recordings only seed 261's changed (19.05 -> 3.71 mm). 0: off.
  double mirror_contest_fit_m = 0.025;
  int mirror_contest_wait_groups = 30;
};

class MarkerLabeller {
 public:
  explicit MarkerLabeller(MarkerLabellerOptions options = {}) : options_(options) {}

  // Rewrites the marker_index of every point of `group` (see the header comment).
  // Learns each marker's usual blob area per camera from the points it is given.
  // `distrusted[m]`: marker m's track is treated as lost for this group (its triangulation from
  // a first Relabel was rejected by Validate): it claims no point by prediction, and is searched
  // for like a lost marker.
  void Relabel(Group* group, const std::vector<const Camera*>& cameras_by_slot, int marker_count,
               const std::vector<bool>& distrusted = {});
  // The marker set's bones (marker index pairs): rigid-ish pairs known before any group.
  void SetBones(const std::vector<Bone>& bones);
  // Starts knowing what `learnt` (a first pass over the same take) learnt about the actor: the
  // distances between the markers that move together (mirrored bones included), measured in
  // rigid_min_frames groups or more, and every marker's size. No track: every marker starts
  // unplaced, as at the start of a take. A distance the whole take measured in fewer groups is
  // learnt again: a bone counts live from bone_min_frames groups on, and in the auto-labelled
  // walk (0.2 px noise, 20% dropout, seed 101) the first pass had measured RFHD only on a ghost
  // (frames 1, 5 and 6: RFHD-RBHD 109 mm, not 171), which then refused the right RFHD in the
  // second pass until frame 98.
  void PrimeFrom(const MarkerLabeller& learnt);
  // As PrimeFrom, for the same take played backwards with sequence numbers mirrored
  // (mirror_sequence - s): every track `forward` had live in group mirror_sequence (its last)
  // starts live there (sequence 0; where it was measured, or predicted when it coasted),
  // moving the other way, so that the backward labelling starts from the forward one's names.
  void StartReversed(const MarkerLabeller& forward, uint64_t mirror_sequence);
  // Per marker, its counterpart on the other side of the body or -1 (MirrorMarkers()).
  void SetMirrors(const std::vector<int>& mirror);
  // Per marker, where it is in the marker set's pose (MarkerSet::pose_m; empty: no pose).
  void SetPose(const std::vector<std::optional<Eigen::Vector3d>>& pose_m) { pose_m_ = pose_m; }
  // Drops (makes missing) the triangulated markers that cannot be right: a live track's marker
  // far from its prediction, a first measurement too noisy (first_max_noise_ratio), or a
  // marker at the wrong distance from the markers it moves rigidly with (or whose distance to
  // one changed by more than max_pair_step_m since the last groups). Returns how many were dropped.
  // Call between triangulation and Update().
  int Validate(Frame3D* frame) const;
  // Exchanges the measurements of two markers at most swap_max_distance_m apart that each fit
  // the other's rigid partners better, by swap_min_gain_m in all, and break none of them: they
  // took each other's blobs (two neighbours merged in the cameras and split again). Returns how
  // many pairs were exchanged. Call before Validate().
  int ExchangeSwapped(Frame3D* frame);
  // Exchanges the measurements of twins (see twin_swap_min_gain_m) whose distances have fitted
  // their mirror images' bones exchanged for twin_swap_groups measured groups. Returns how many
  // pairs were exchanged. Call after Validate(), before Update().
  int ExchangeMirroredTwins(Frame3D* frame);
  // Takes the group's triangulated markers as the tracks' new measurements.
  void Update(const Frame3D& frame);
  // Marker m's track segment: a number that changes whenever its track starts again (first
  // measured, found again after it was lost, or after Validate refused its prediction's
  // points), the same while it is followed (coasting included); 0: never measured.
  uint32_t Segment(size_t m) const { return m < tracks_.size() ? tracks_[m].segment : 0; }
  // The earlier positions of the markers the last Relabel() named from their bones (the
  // orphans it followed before deciding), oldest first.
  const std::vector<EarlierMeasurement>& earlier() const { return earlier_; }
  // The merged blobs of the last Relabel() whose members are all live tracks (merged_blobs.h).
  const std::vector<MergedBlob>& merged_blobs() const { return merged_blobs_; }
  // Where every live track is expected in group `sequence` (nullopt: no live track).
  std::vector<std::optional<Eigen::Vector3d>> Predictions(uint64_t sequence,
                                                          int marker_count) const;

 private:
  struct PairDistance {  // between two markers, over the groups where both were measured
    int frames = 0;
    float mean_m = 0, deviation_m = 0;
    float last_m = 0;            // the latest measured distance
    uint64_t last_sequence = 0;  // its group
    bool bone = false;           // a bone of the marker set
  };
  struct Track {
    bool live = false;
    bool ever_measured = false;
    Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
    Eigen::Vector3d velocity_m_per_group = Eigen::Vector3d::Zero();
    uint64_t sequence = 0;  // of the last measurement
    // Measured from two of its positions, or taken from a neighbour's that was: a track
    // started in a take's first group (every neighbour new too) only knows where it is.
    bool velocity_known = false;
    // The marker's disc area scaled to 1 m depth and unit focal length (m^2): its size, the
    // same in every camera and at every depth (the blob's edge taken off: DiscAreaPx).
    std::vector<float> size_samples;  // the first ones, until their trimmed mean is taken
    float usual_size = 0;             // 0: not known yet
    uint32_t segment = 0;             // Segment()
  };
  // One camera's labelling in progress.
  struct ViewLabels {
    View* view;
    const Camera* camera;
    std::vector<int> label;          // per point
    std::vector<bool> point_taken;   // per point: labelled, or a merged blob
    std::vector<bool> marker_taken;  // per marker: has its point (or is hidden) in this camera
    // Per point: the live marker nearest it left it for its size alone (LooksMerged), or -1.
    std::vector<int> large_for = {};
  };
  bool IsLive(const Track& track, uint64_t sequence) const;
  // Never measured, or lost for longer than max_extrapolation_groups: nothing says where it is.
  bool Unplaced(const Track& track, uint64_t sequence) const;
  // Whether an unplaced marker other than m could be at x: within max_bone_length_m of each of
  // its live bone partners, or anywhere when none is live.
  bool OtherUnplacedMarkerCouldBeAt(size_t m, const Eigen::Vector3d& x, uint64_t sequence) const;
  Eigen::Vector3d Predict(const Track& track, uint64_t sequence) const;
  void RecordMergedBlobs(const View& view, const Camera& camera, const std::vector<bool>& merged,
                         const std::vector<Eigen::Vector2d>& predicted,
                         const std::vector<bool>& predicts, const std::vector<int>& nearest_point,
                         const std::vector<double>& depth_m, ViewLabels* out);
  ViewLabels LabelByLiveTracks(View* view, const Camera& camera, uint64_t sequence,
                               int marker_count);
  // How far (m) a marker lost for `groups_lost` groups is searched for from where it was.
  double ReacquireRadius(double groups_lost) const;
  // Whether a marker not live could be in the point's blob (client_merged_needs_lost_marker).
  bool LostMarkerNear(const Camera& camera, const protocol::Point2D& point,
                      uint64_t sequence) const;
  // The predicted positions of marker m's live bone partners (the marker set's bones), and
  // their indices in `indices` when given.
  std::vector<Eigen::Vector3d> LiveBonePartners(size_t m, uint64_t sequence,
                                                std::vector<int>* indices = nullptr) const;
  // Whether marker m, never measured or lost for longer than max_extrapolation_groups, could be
  // at pixel `at`: within max_bone_length_m of each of its live bone partners (in the image, at
  // the partner's depth); anywhere without one.
  bool UnplacedMarkerCouldBeAt(const Camera& camera, const Eigen::Vector2d& at, size_t m,
                               uint64_t sequence) const;
  static constexpr size_t kMaxCandidatesPerView = 4;
  static constexpr size_t kMaxPairViews = 6;
  // The views hypotheses are triangulated from, pairwise: the kMaxPairViews with the fewest
  // candidates (the least ambiguous; every view still confirms), in view order. Bounds the work
  // with 16 cameras.
  static std::vector<size_t> PairViews(const std::vector<std::vector<int>>& candidates);
  static Eigen::Vector2d PixelOf(const ViewLabels& view, int point);
  // The points of the `keep` smallest distances of (distance, point) pairs, nearest first.
  static std::vector<int> NearestPoints(std::vector<std::pair<double, int>> by_distance,
                                        size_t keep);
  struct Reacquisition;
  bool Plausible(const Reacquisition& r) const;
  // Whether the client labelled `point` as a marker other than m that is Unplaced.
  bool ClientNamedUnplaced(const protocol::Point2D& point, int m, uint64_t sequence) const;
  struct Reacquisition {
    std::vector<std::pair<size_t, int>> points;  // (index into the views, point)
    Eigen::Vector3d position_m;
    double fit = 0;               // distance from where the marker could be / the search radius
    bool motion_unknown = false;  // the track's velocity is not known: any fit is near
    int rigid_support = 0;        // live rigid partners at the right distance
    double distance_m = 0;        // from where the marker could be
    bool Better(const Reacquisition& other, double same_distance_m) const;
  };
  void Reacquire(std::vector<ViewLabels>* views, uint64_t sequence, int marker_count);
  // The live tracks that claimed fewer than 2 cameras' points (search_starved), or 2 with one
  // far from the prediction (two_view_recheck_px): their points are released, they join `lost`,
  // and `released` (per marker) holds the points each keeps if it is not found elsewhere.
  void ReleaseStarved(std::vector<ViewLabels>* views, uint64_t sequence, int marker_count,
                      std::vector<int>* lost,
                      std::vector<std::vector<std::pair<size_t, int>>>* released);
  // Where a lost track's last velocity would have carried it by `sequence` (at most
  // max_extrapolation_groups on), and x's distance from the path there from its last position.
  Eigen::Vector3d PathEnd(const Track& track, uint64_t sequence) const;
  double PathDistance(const Track& track, uint64_t sequence, const Eigen::Vector3d& x) const;
  // Whether another marker searched for (`searching`: lost or starved, not found yet in this
  // group) fits two of r's points better than marker m does (a smaller fit, its rigid distances
  // kept), even where its own hypothesis there was refused: for hypotheses beyond far_fit.
  bool AnotherLostMarkerFitsBetter(
      const Reacquisition& r, int m, uint64_t sequence,
      const std::vector<std::optional<Eigen::Vector3d>>& live_positions,
      const std::vector<bool>& searching, PairTriangulations* pairs) const;
  // Of the exactly 2 points marker m claimed (in view order), the one to give up
  // (two_view_recheck_px), or nullopt.
  std::optional<size_t> FartherOfTwoViews(const std::vector<ViewLabels>& views, int m,
                                          uint64_t sequence) const;
  std::optional<Reacquisition> BestReacquisition(
      const std::vector<ViewLabels>& views, const Track& track, uint64_t sequence,
      const std::vector<std::optional<Eigen::Vector3d>>& live_positions,
      const std::vector<bool>& searching, PairTriangulations* pairs) const;
  // nullopt: (m, n) not known to move rigidly; else whether `distance_m` fits their distance.
  std::optional<bool> PairFits(size_t m, size_t n, double distance_m) const;
  // Whether x, where lost marker m is hypothesised, fits the bone of m's twin (not live) to a
  // live shared partner better than m's own by twin_reacquire_gain_m.
  bool NearerTwinsBones(size_t m, const Eigen::Vector3d& x,
                        const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const;
  // nullopt: (m, n) not known to move rigidly; else how far from their mean distance a distance
  // fits (PairFits).
  std::optional<double> PairTolerance(size_t m, size_t n) const;
  // A bone's learnt length that names and twins can be judged by: measured in rigid_min_frames
  // groups, varying no more than bone_max_deviation_m.
  bool SteadyLength(const PairDistance& pair) const {
    return pair.frames >= options_.rigid_min_frames &&
           pair.deviation_m <= options_.bone_max_deviation_m;
  }
  // A bone of the marker set whose length is known well enough to check a distance by (within
  // bone_tolerance_m): measured in bone_min_frames groups, varying no more than
  // bone_max_deviation_m.
  bool KnownBone(const PairDistance& pair) const {
    return pair.bone && pair.frames >= options_.bone_min_frames &&
           pair.deviation_m <= options_.bone_max_deviation_m;
  }
  struct SwapCost {  // of one marker's measurement against its rigid partners' (ExchangeSwapped)
    int partners = 0;
    double as_is_m = 0, exchanged_m = 0;  // sum of |distance - mean|
    bool exchanged_breaks = false;
  };
  struct TwinCheck {  // ExchangeMirroredTwins
    int a = -1, b = -1;
    int mirror_a = -1, mirror_b = -1;
    std::vector<std::pair<int, int>> partners;  // shared partners and their mirror images
    int evidence = 0;                           // measured groups in a row that looked exchanged
  };
  // The twins of the marker set's bones and mirrors (SetBones, SetMirrors), both ways round.
  void FindTwins();
  // nullopt: not both twins and a partner with known image bones measured; else whether the
  // twins fit the images' bones better exchanged (twin_swap_min_gain_m).
  std::optional<bool> LooksExchanged(const TwinCheck& twins, const Frame3D& frame) const;
  SwapCost CostAgainstPartners(const Frame3D& frame, size_t m, size_t other,
                               const Eigen::Vector3d& as_is_m,
                               const Eigen::Vector3d& exchanged_m) const;
  // nullopt: x is on a live marker or breaks a rigid distance; else how many rigid partners
  // confirm it.
  std::optional<int> RigidSupport(
      const Track& track, const Eigen::Vector3d& x,
      const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const;
  size_t PairIndex(size_t a, size_t b) const;
  // The running median reprojection error of markers seen by 3+ cameras (typical_rms_px_).
  void UpdateTypicalRms(const Frame3D& frame);
  void UpdatePairDistances(const Frame3D& frame);
  void MarkBones();
  int RigidViolations(const Frame3D& frame, size_t m, int* checked) const;
  // Markers never measured yet: the clients' labels (the user's or the synthetic truth's
  // initialization). Named by one camera only (auto-labelling: the others send unlabelled
  // blobs), the marker is found in the others by MatchAcrossCameras. A marker lost for longer
  // than max_extrapolation_groups (nothing says where it is any more) is named again the same
  // way when one camera names it (with two or more, Reacquire decides): LBHD, seen once early in
  // the CMU walk, was lost from frame 44 to 56 with cam3 naming it and cam2 seeing it apart.
  // Markers a camera gave on one blob in its naming frame (points of area 0 next to a kMerged
  // blob, protocol::IsGivenPosition) are named all together or not at all: named alone, the
  // first found tracks on and takes its unnamed neighbours' points in the next frames (LTOE on
  // LMT5's, the CMU walk at seed 41).
  void LabelNewMarkers(std::vector<ViewLabels>* views, uint64_t sequence, int marker_count);
  // The first point per view labelled m by its client that nothing took, in views where m has
  // none yet.
  std::vector<std::pair<size_t, int>> NamedPoints(const std::vector<ViewLabels>& views,
                                                  int m) const;
  // Unplaced marker m's points from its clients' labels (found by MatchAcrossCameras when one
  // camera names it, with where it is), or nullopt.
  struct NewMarkerMatch {
    std::vector<std::pair<size_t, int>> points;
    std::optional<Eigen::Vector3d> position_m;
  };
  std::optional<NewMarkerMatch> FindNewMarker(
      const std::vector<ViewLabels>& views, int m, uint64_t sequence,
      const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const;
  static void ApplyNewMarker(std::vector<ViewLabels>* views, int m,
                             const std::vector<std::pair<size_t, int>>& points);
  // Per marker, the unplaced markers one camera gave on one blob (their given points nearest
  // the same kMerged blob), listed at the first of them; empty elsewhere.
  std::vector<std::vector<int>> GivenOnOneBlob(const std::vector<ViewLabels>& views,
                                               uint64_t sequence, int marker_count) const;
  // Where the given view (the one of `points` that is a given position) sees the point the
  // others triangulate to; nullopt without a given view or two others that place it.
  static std::optional<Eigen::Vector2d> SeenFromGivenView(
      const std::vector<ViewLabels>& views, const std::vector<std::pair<size_t, int>>& points);
  // Which of `members` each of `found` is: the one whose given pixel the point (triangulated
  // from its measured views only) projects nearest to in the naming camera, over the whole
  // group (the assignment of least total miss). nullopt when another assignment misses by less
  // than given_order_margin_px more, a point misses its marker's given pixel by more than
  // given_fit_px, or a point cannot be placed without its given view. LabelNewMarkers asks it
  // for at most max_given_on_one_blob members (n! assignments).
  std::optional<std::vector<int>> GivenOrder(const std::vector<ViewLabels>& views,
                                             const std::vector<int>& members,
                                             const std::vector<NewMarkerMatch>& found) const;
  // The views' points that are the named marker m, and where it is: along the named point's
  // epipolar lines, the match the most cameras confirm (min_views_to_name at least); a rival as
  // well confirmed (not near it, nor on the same points) refuses it.
  std::optional<std::pair<std::vector<std::pair<size_t, int>>, Eigen::Vector3d>> MatchAcrossCameras(
      const std::vector<ViewLabels>& views, std::pair<size_t, int> named, int m,
      const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const;
  // Where marker m's centre is in each of the view's merged blobs (taken, given to no marker)
  // that live markers fell on, if m is in it too: a merged blob's centroid c is the area-weighted
  // mean of its members' centres (merged_blobs.h), so with the live members' predicted centres
  // p_s (weights w_s) m's is (c (sum w_s + w_m) - sum w_s p_s) / w_m. A blob no larger than its
  // largest live member is not merged with m. marker_labeller_merged_support.cc.
  std::vector<Eigen::Vector2d> CentresInMergedBlobs(
      const ViewLabels& view, int m,
      const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const;
  // How many views not in `clean` (and not `skip`) have a merged blob that holds m at x_m: one
  // of its CentresInMergedBlobs within merged_support_inlier_px of x_m's projection. `centres`
  // caches CentresInMergedBlobs per view (one entry per view, filled when first needed).
  using MergedCentres = std::vector<std::optional<std::vector<Eigen::Vector2d>>>;
  int MergedConfirmations(const std::vector<ViewLabels>& views, int m, const Eigen::Vector3d& x_m,
                          const std::vector<std::pair<size_t, int>>& clean, size_t skip,
                          const std::vector<std::optional<Eigen::Vector3d>>& live_positions,
                          MergedCentres* centres) const;
  // Marker m's apparent size (Track::usual_size), every marker's until its own is known.
  float ExpectedSize(size_t m) const {
    return m < tracks_.size() && tracks_[m].usual_size > 0 ? tracks_[m].usual_size : usual_size_;
  }
  // A blob of `blob_area_px` at depth_m: more than `ratio` (merge_area_ratio) times the
  // marker's blob?
  bool LooksMerged(const Track& track, double blob_area_px, double depth_m, double focal_px,
                   std::optional<double> ratio = std::nullopt) const;
  // A thresholded blob reaches past its disc by blob_edge_px: the disc's area from the blob's
  // and back (pixels^2), a disc's size (Track::usual_size) from a blob at depth_m, and the blob
  // area a size should give there.
  double DiscAreaPx(double blob_area_px) const;
  double BlobAreaPx(double disc_area_px) const;
  float SizeOf(double blob_area_px, double depth_m, double focal_px) const;
  double ExpectedBlobAreaPx(float size, double depth_m, double focal_px) const;
  // Removes the points whose blob looks merged; false when one of the first two (the pair the
  // hypothesis was triangulated from) went.
  // `single_ratio`: the bound for every point (default: merged_min_area_ratio for a point its
  // client flagged merged, merge_area_ratio for the others).
  bool DropMergedLooking(const Track& track, const std::vector<ViewLabels>& views,
                         const Eigen::Vector3d& x_m, std::vector<std::pair<size_t, int>>* points,
                         std::optional<double> single_ratio = std::nullopt) const;
  // Learns the size of the marker (and every marker's) from a blob it was given at depth_m.
  void LearnSize(Track& track, double blob_area_px, double depth_m, double focal_px);
  // The nearest of `candidates[v]` to x's projection within reacquire_inlier_px, for every view
  // v not yet in `points`: the cameras that confirm a hypothesis.
  void AddSupport(const std::vector<ViewLabels>& views,
                  const std::vector<std::vector<int>>& candidates, const Eigen::Vector3d& x,
                  std::vector<std::pair<size_t, int>>* points) const;
  // Bone naming (see MarkerLabellerOptions::name_by_bones): marker_labeller_bone_naming.cc.
  struct Orphan {
    std::vector<std::pair<size_t, int>> points;
    Eigen::Vector3d position_m;
    double rms_px = 0;  // of all its points
  };
  struct PendingName {  // an orphan a marker has been given in consecutive groups
    Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
    uint64_t sequence = 0;
    int groups = 0;
    int contested_groups = 0;  // waited for mirrored lengths (mirror_contest_wait_groups)
    bool clean = false;        // the last orphan may be given as an earlier measurement
    std::vector<EarlierMeasurement> chain;  // the clean orphans of those groups but the last
  };
  void NameByBones(std::vector<ViewLabels>* views, uint64_t sequence, int marker_count);
  // The live marker (not m) in m's place (name_exchange_min_gain_m) when m is named on an orphan
  // at orphan_m, or -1.
  int LiveMarkerInPlaceOf(int m, const Eigen::Vector3d& orphan_m, uint64_t sequence,
                          const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const;
  // Live marker n becomes m in this group's labels and in what was learnt (its track, its
  // distances); n gets m's track, never measured, for the orphan to start.
  void GiveName(std::vector<ViewLabels>* views, int n, int m);
  // rigid_naming_support: see MarkerLabellerOptions.
  struct RigidNaming {
    std::vector<std::pair<size_t, int>> points;  // sorted
    Eigen::Vector3d position_m;
  };
  void NameByRigidPartners(std::vector<ViewLabels>* views, uint64_t sequence, int marker_count);
  std::optional<RigidNaming> FindByRigidPartners(
      const std::vector<ViewLabels>& views, int m,
      const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const;
  // Per view, the free points within reach_m of centre_m: unlabelled, flagged merged or named m
  // by the client.
  std::vector<std::vector<int>> RigidNamingCandidates(const std::vector<ViewLabels>& views, int m,
                                                      const Eigen::Vector3d& centre_m,
                                                      double reach_m) const;
  // The lengths of the bones from marker m to `partners` in the pose (name_by_pose), or empty
  // when one is not known.
  std::vector<double> PoseBoneLengths(size_t m, const std::vector<int>& partners) const;
  // The learnt length of marker m's bone to p (KnownBone), or nullopt.
  std::optional<double> LearntBoneLength(size_t m, int p) const;
  // Marker m's mirror image (SetMirrors), or m itself when it has none.
  int MirrorImage(int m) const;
  // For a contest of unnamed m and `rival` (mirror_contest_fit_m): the mirrored lengths of m's
  // bones to `partners` (known bones), empty when not known yet, nullopt when they cannot be
  // known while both are unnamed: m has no mirror image, or a mirrored bone is the rival's
  // (LBHD and RBHD, each other's images) or m's own (LFHD-RFHD).
  std::optional<std::vector<double>> ContestMirroredLengths(int m, const std::vector<int>& partners,
                                                            int rival) const;
  // The lengths of the bones mirroring those from marker m to `partners` (name_by_mirror), or
  // empty when one is not known: by SteadyLength, or where `known_bones_suffice` by KnownBone.
  std::vector<double> MirroredBoneLengths(size_t m, const std::vector<int>& partners,
                                          bool known_bones_suffice = false) const;
  // Per view, the unclaimed unlabelled points within max_bone_length_m of a partner (nearest
  // first, a few).
  std::vector<std::vector<int>> OrphanCandidates(
      const std::vector<ViewLabels>& views, const std::vector<Eigen::Vector3d>& partners_m) const;
  // The orphans among the candidates: pairs of views triangulated, confirmed by the other
  // views (clean points and merged blobs), at least min_views_to_name cameras, one per 3D point.
  // An orphan that shares two or more 2D points with a better supported one (more cameras,
  // then a smaller reprojection error of all its points) is dropped: a ghost of two markers'
  // blobs paired across cameras. One shared point is allowed: two markers merged in one camera.
  std::vector<Orphan> ExclusiveOrphans(const std::vector<ViewLabels>& views,
                                       std::vector<Orphan> orphans) const;
  std::vector<Orphan> FindOrphans(
      const std::vector<ViewLabels>& views, uint64_t sequence,
      const std::vector<std::vector<int>>& candidates,
      const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const;

  MarkerLabellerOptions options_;
  std::vector<Track> tracks_;
  float usual_size_ = 0;    // every marker's blobs together (see Track::usual_size); 0: none yet
  size_t pair_stride_ = 0;  // markers the pair table was made for
  std::vector<PairDistance> pair_distances_;  // pair_stride_ x pair_stride_
  std::vector<Bone> bones_;
  std::vector<int> mirror_;  // per marker (SetMirrors)
  std::vector<TwinCheck> twin_checks_;
  // Per marker (SetPose).
  std::vector<std::optional<Eigen::Vector3d>> pose_m_;
  std::vector<MergedBlob> merged_blobs_;    // of the last group
  std::vector<bool> distrusted_;            // of the last Relabel
  std::vector<PendingName> pending_names_;  // per marker
  // A group labelled again (after Validate) starts from the names pending before its first pass.
  std::vector<PendingName> pending_at_group_start_;
  std::optional<uint64_t> relabelled_sequence_;
  std::vector<EarlierMeasurement> earlier_;  // of the last Relabel
  uint32_t segments_started_ = 0;            // Segment()
  double typical_rms_px_ = 0;                // of a marker seen by 3+ cameras (Update)
  bool typical_known_ = false;
};

}  // namespace mocap
