#include "builtin.hpp"

namespace mimic {

// One declaration and one call per strategy, so that none can be lost by the linker.
StrategyInfo<Correspondence> ratio_info();
StrategyInfo<PairFilter> crossing_info();
StrategyInfo<Deformation> laplacian_info();
StrategyInfo<Transfer> displacement_info();
StrategyInfo<Transfer> deformation_transfer_info();

void register_builtin_plugins(Registry& r) {
  r.correspondence.add(ratio_info());
  r.filter.add(crossing_info());
  r.deformation.add(laplacian_info());
  r.transfer.add(displacement_info());
  r.transfer.add(deformation_transfer_info());
}

}  // namespace mimic
