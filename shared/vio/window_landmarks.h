#pragma once

// Landmark bookkeeping of the window: new landmarks are anchored in a new keyframe (in the
// first camera that sees them there), their inverse distance from the anchor frame's other
// cameras (stereo) or, later, from the window's other frames (motion parallax); when the anchor
// keyframe is about to be marginalized, a landmark the newest frame still tracks moves its anchor
// to the next keyframe that observes it instead of leaving with it.
//
// Two rules keep the window supplied on long forward runs, where tracks outlive the window and
// many end while their anchor is still in it:
//   - The budget that refuses new landmarks (max_landmarks) counts the initialized landmarks the
//     newest frame observes: what tracking needs. Counting every landmark of the window let the
//     ended tracks fill it and refuse the new ones. Ended tracks still add terms to the keyframe
//     solves until their anchor leaves, so a second, looser cap (max_window_landmarks) bounds
//     all of them.
//   - Anchor handover (HandOverAnchors) for a landmark the newest frame still tracks, instead of
//     marginalizing it with its anchor and starting a new landmark for the same track at the
//     next keyframe: that took every landmark of the bootstrap keyframe at once (the frame after
//     saw none) and made mono re-triangulate from scratch. The marginalized keyframe's
//     observation of a handed-over landmark is dropped, not marginalized (as OKVIS does): a
//     little information is lost, none is counted twice (VINS-Mono marginalizes it and keeps
//     the landmark), and the prior gains no landmark block. A landmark whose track has ended
//     still leaves with its anchor, into the prior: handing those over too kept ~1800 landmarks
//     in the window and lost the information of their oldest observation for nothing.
// Measured with vio_bench --dataset on out/shared5/session_00 / _01 (60 s sim city stereo, one
// core), the old rule -> budgets 300 / 600: tracked landmarks per frame mean 154 -> 233 / 146 ->
// 230, frames under 100 tracked 272 -> 3 / 302 -> 6, ms per frame p99 22.5 -> 23.1 / 19.3 ->
// 23.8, but longmapd's frame-to-pose p99 rose to 27-29 ms. The defaults, 200 / 400, keep
// session_01 at mean 153, 77 frames under 100, p99 16.0 ms (ATE 0.083 %), and longmapd at p99
// 21-23 ms; 250 / 400: mean 160, p99 18.9 ms; 400 / 800: mean ~300, p99 ~33 ms. On the 40 s
// straight corridor of landmark_budget_test: min tracked 0 -> 182 of 200.

#include "shared/core/status.h"
#include "shared/sensors/rig.h"
#include "shared/vio/triangulation.h"
#include "shared/vio/window_state.h"

namespace longmap::vio {

struct LandmarkOptions {
  TriangulationOptions stereo{/*min_parallax_deg=*/0.15, /*min_distance_m=*/0.1,
                              /*max_distance_m=*/100.0, /*max_ray_error_deg=*/0.5};
  TriangulationOptions motion{/*min_parallax_deg=*/1.0, /*min_distance_m=*/0.1,
                              /*max_distance_m=*/100.0, /*max_ray_error_deg=*/0.5};
  int max_landmarks = 200;         // initialized landmarks the newest frame observes; at it, no new
                                   // ones are initialized (count; see the file comment)
  int max_window_landmarks = 400;  // all initialized landmarks of the window, ended tracks
                                   // included: bounds the keyframe solve (count)

  core::Status Validate() const;
};

// Anchors a landmark for every track of `keyframe` that has none yet, and initializes it by
// stereo when the keyframe's other cameras see it. Returns the number created.
int CreateLandmarks(const sensors::Rig& rig, const LandmarkOptions& options, WindowFrame* keyframe,
                    WindowState* state);

// Tries to initialize every uninitialized landmark from the observations in the window's frames
// after its anchor, at their current pose estimates, while the budget lasts. Returns the number
// initialized.
int TriangulatePendingLandmarks(const sensors::Rig& rig, const LandmarkOptions& options,
                                WindowState* state);

// Before the oldest frame is marginalized: re-anchors every landmark anchored there that the
// newest frame observes in the first later frame that observes it, in that frame's first camera
// that does, with the bearing of that observation and (initialized ones) the inverse distance of
// the current point estimate along it, rho' = 1 / (b' . p_Ca'). A landmark the newest frame does
// not observe, or whose point is not in front of the new anchor camera, keeps its anchor and
// leaves with it. Returns the number moved.
int HandOverAnchors(const sensors::Rig& rig, WindowState* state);

}  // namespace longmap::vio
