// strategy: the strategy families' interfaces, their registries, and plugins from outside.
// This file: the base points' names, in mimic's order.
#include "mimic/strategy/detector.hpp"

namespace mimic {

const std::array<const char*, kBasePointCount>& base_point_names() {
  static const std::array<const char*, kBasePointCount> names{
      "R_eye_outer_corner", "R_eye_upper_lid_outer", "R_eye_upper_lid_inner", "R_eye_inner_corner",
      "R_eye_lower_lid_inner", "R_eye_lower_lid_outer", "L_eye_inner_corner", "L_eye_upper_lid_inner",
      "L_eye_upper_lid_outer", "L_eye_outer_corner", "L_eye_lower_lid_outer", "L_eye_lower_lid_inner",
      "nose_bridge_upper", "nose_bridge_lower", "nose_tip", "nose_R_alar_base",
      "nose_R_nostril", "nose_subnasale", "nose_L_nostril", "nose_L_alar_base",
      "mouth_R_corner", "upper_lip_R_lateral", "upper_lip_R_peak", "upper_lip_top_center",
      "upper_lip_L_peak", "upper_lip_L_lateral", "mouth_L_corner", "lower_lip_L_lateral",
      "lower_lip_L_medial", "lower_lip_bottom_center", "lower_lip_R_medial", "lower_lip_R_lateral"};
  return names;
}

}  // namespace mimic
