#pragma once
// Approach and rebound velocities of a bounce from a tracked trajectory: the particle's centroid
// in successive frames, already converted to metres. The procedure of a drop test filmed at high
// speed (paper section 2.3.3; the 510 fps camera of section 2.3.2): the velocities just before and
// just after the collision are read off free-flight fits on either side of it.
//
// Flight or contact is told by the second difference of the height, the acceleration over three
// successive frames (spacing h1 = t_k - t_{k-1}, h2 = t_{k+1} - t_k),
//
//     a_k = 2 ((z_{k+1} - z_k) / h2 - (z_k - z_{k-1}) / h1) / (h1 + h2),
//
// which is -g in free flight and far from it when the three frames straddle a contact: a
// rebound changes the vertical velocity by metres per second within one frame interval, i.e.
// thousands of m/s^2 at 510 fps, whereas the centroid noise of a tracked object a few tens of
// pixels across gives a few to ten m/s^2 (sqrt(6) sigma_z fps^2: 0.01 mm of centroid noise is
// 6 m/s^2 at 510 fps). Stencils with |a_k + g| above the larger of acceleration_tolerance and six
// robust standard deviations of |a_k + g| over the whole film are contact.
// The impact is the cluster of contact stencils from the first one on (a tumbling stalk hits
// with one end, then the other: several contacts a few frames apart); it ends where
// `settle_frames` flight stencils follow one another. Frames of the cluster are not fitted.
//
// Either side is fitted by least squares, over `fit_frames` frames next to the impact:
//
//     z(t) = c0 + c1 (t - t_m) + c2 (t - t_m)^2,   x(t) = d0 + d1 (t - t_m),
//
// with c2 free (2 c2 should then come out as -g: a check of the length scale and the frame rate)
// or fixed at -g/2. The velocities are the fits' derivatives at the moments the particle touches
// the plate and leaves it, not at the nearest frames: that removes a bias of g / fps (0.02 m/s at
// 510 fps) on each, and, for a stalk that rocks from one end to the other, the g x (several ms)
// its centroid loses between the first touch and the last release.
//  - With the plate's height known (the plate is in the picture) and the silhouette's lowest point
//    tracked: the touch is when the approach fit, lowered by the mean centroid-to-bottom distance
//    of the approach frames (constant: a dropped particle does not turn), reaches the plate; the
//    release is when a quadratic through the bottom heights of the first rebound frames (the
//    particle turns now, so its own fit) comes down to the plate, going back in time.
//  - Otherwise (or if either root is not among the frames left out) both are t_c, where the two
//    fitted parabolas z meet: right for a single short contact, late for a rocking one.
#include <cstddef>
#include <limits>
#include <span>
#include <string_view>

#include "imaging/parameter.hpp"

namespace calbench::imaging::track {

/// One tracked frame: time and the centroid in the picture plane, x horizontal, z up.
struct TrackedPoint {
  double time;  ///< [s]
  double x;     ///< [m]
  double z;     ///< [m]
  double bottom = std::numeric_limits<double>::quiet_NaN();  ///< [m] lowest point of the silhouette, if tracked
};

inline constexpr ParameterSpec acceleration_tolerance_spec{
    "acceleration_tolerance", "m/s^2", 5.0, 0.01, 1e4,
    "least |a + g| of three successive frames that counts as contact (raised to 6 sd of the film's noise)"};
inline constexpr ParameterSpec fit_frames_spec{"fit_frames", "1", 10.0, 3.0, 1000.0,
                                               "frames fitted on each side of the impact"};
inline constexpr ParameterSpec settle_frames_spec{
    "settle_frames", "1", 3.0, 1.0, 100.0, "successive free-flight frames that end an impact (a cluster of contacts)"};

struct FlightOptions {
  double gravity = 9.81;  ///< [m/s^2] the local g, known to the experimenter
  double acceleration_tolerance = acceleration_tolerance_spec.default_value;
  int fit_frames = static_cast<int>(fit_frames_spec.default_value);
  int min_fit_frames = 4;  ///< fewer frames on a side than this is an error
  int settle_frames = static_cast<int>(settle_frames_spec.default_value);
  bool fit_gravity = true;  ///< free curvature; false fixes it at -g/2
  double plate_height = std::numeric_limits<double>::quiet_NaN();  ///< [m] in the picture's z; NaN: unknown
  int release_frames = 4;   ///< rebound frames whose bottom heights locate the release
  /// Throws std::invalid_argument naming `where` and the key when a value is out of range.
  void validate(std::string_view where) const;
};

/// value(t) = c0 + c1 (t - t_mid) + c2 (t - t_mid)^2
struct Quadratic {
  double t_mid = 0.0, c0 = 0.0, c1 = 0.0, c2 = 0.0;
  double value(double t) const { return c0 + (t - t_mid) * (c1 + c2 * (t - t_mid)); }
  double slope(double t) const { return c1 + 2.0 * c2 * (t - t_mid); }
};

/// One free-flight side of the bounce.
struct FlightFit {
  Quadratic z;             ///< [m] height
  Quadratic x;             ///< [m] horizontal (c2 = 0)
  std::size_t first = 0;   ///< index of the first fitted point
  std::size_t count = 0;   ///< points fitted
  double rms_z = 0.0;      ///< [m] rms residual of the height fit
  double rms_x = 0.0;      ///< [m]
  double acceleration() const { return 2.0 * z.c2; }  ///< [m/s^2] fitted (or the fixed -g)
};

struct Bounce {
  FlightFit approach, rebound;
  std::size_t lowest = 0;            ///< index of the lowest point
  std::size_t impact_first = 0;      ///< first point not fitted (start of the contact cluster)
  std::size_t impact_last = 0;       ///< last point not fitted
  std::size_t contact_stencils = 0;  ///< stencils in the cluster found to be contact
  double acceleration_threshold = 0; ///< [m/s^2] |a + g| above which a stencil was contact
  double impact_time = 0.0;          ///< [s] t_c, where the two fits meet
  bool fits_meet = true;             ///< false: t_c is the middle of the excluded interval
  double touch_time = 0.0;           ///< [s] the approach velocity is taken here
  double release_time = 0.0;         ///< [s] the rebound velocity is taken here
  bool timed_by_plate = false;       ///< touch and release from the plate; false: both are t_c
  double approach_vx = 0, approach_vz = 0;  ///< [m/s] at touch_time
  double rebound_vx = 0, rebound_vz = 0;    ///< [m/s] at release_time
  double approach_speed() const;     ///< [m/s] in the picture plane
  double rebound_speed() const;
};

/// Finds the impact in `points` (one per frame, increasing time; frames where the particle was
/// not found left out: a gap longer than 1.5 frame intervals breaks a free-flight run) and fits
/// both sides. Throws std::invalid_argument naming `where` when there is no impact (no contact
/// stencil) or a side has fewer than min_fit_frames flight frames.
Bounce analyse_bounce(std::span<const TrackedPoint> points, const FlightOptions& options, std::string_view where);

}  // namespace calbench::imaging::track
