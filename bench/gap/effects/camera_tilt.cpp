// The repose photographs taken with the camera pitched down (or up) instead of level. The paper
// photographs the pile "along +X and +Y" and fits the boundary in the picture (Liu et al., cotton
// stalk DEM calibration, open access, section 2.4.1, Figure 6) without saying how the camera was
// levelled. A camera pitched by alpha sees heights shortened by cos(alpha) and the depth of the pile
// and of the paved chassis (0.34 m across) lifted by sin(alpha): the far half of the chassis rises
// into the base strip, the toe sinks behind it, and the fitted angle, height and base move.
// Range: +-3 deg, a tripod levelled by eye (a spirit level gets within 1 deg); at 3 deg the
// chassis' far edge is lifted 0.17 m x sin(3 deg) = 9 mm in the picture. From about 5 deg
// on, the raised pavement joins the pile's silhouette out to the frame's edge on some seeds, so the
// picture cannot be measured at all: that is a photograph to retake, not a gap to diagnose.
// Neutral: 0 deg, the level camera of the baseline.
#include "bench/gap/effect.hpp"

namespace calbench::gap {
namespace {

std::vector<std::string> overrides(const std::string&, const EffectValue& v, const config::Table&) {
  return {assign("views.tilt_deg", number_of(v))};
}

}  // namespace

const EffectRegistration camera_tilt{
    {"camera_tilt", "observation",
     "the pile's cameras pitched down (+) or up (-) instead of level: a tilt error of the photographs of 2.4.1",
     {"tilt_deg", "deg", "views.tilt_deg of the repose test: pitch of both views, down positive", 0.0, -3.0, 3.0, {}},
     {"repose"},
     overrides}};

}  // namespace calbench::gap
