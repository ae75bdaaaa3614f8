#include "builtin.hpp"

namespace mimic {

// One declaration and one call per strategy, so that none can be lost by the linker.
StrategyInfo<Correspondence> ratio_info();
StrategyInfo<PairFilter> crossing_info();
StrategyInfo<Correspondence> closest_info();
StrategyInfo<Correspondence> normal_info();
StrategyInfo<PairFilter> distance_info();
StrategyInfo<PairFilter> normal_angle_info();
StrategyInfo<PairFilter> one_to_one_info();
StrategyInfo<PairFilter> boundary_info();
StrategyInfo<Deformation> laplacian_info();
StrategyInfo<Deformation> arap_info();
StrategyInfo<Deformation> graph_info();
StrategyInfo<Transfer> displacement_info();
StrategyInfo<Transfer> deformation_transfer_info();
StrategyInfo<Detector> dlib68_info();

void register_builtin_plugins(Registry& r) {
  r.correspondence.add(ratio_info());
  r.filter.add(crossing_info());
  r.correspondence.add(closest_info());
  r.correspondence.add(normal_info());
  r.filter.add(distance_info());
  r.filter.add(normal_angle_info());
  r.filter.add(one_to_one_info());
  r.filter.add(boundary_info());
  r.deformation.add(laplacian_info());
  r.deformation.add(arap_info());
  r.deformation.add(graph_info());
  r.transfer.add(displacement_info());
  r.transfer.add(deformation_transfer_info());
  r.detector.add(dlib68_info());
}

}  // namespace mimic
