#include "control/SearchStrategy.h"

#include "control/AdaptiveStrategy.h"
#include "control/FixedStrategy.h"
#include "control/JacobianStrategy.h"

namespace vrcm {

std::unique_ptr<SearchStrategy> makeStrategy(const RunParameters& params, double toleranceDeg) {
    switch (params.strategy) {
        case StrategyKind::Fixed: return std::make_unique<FixedStrategy>(params.fixed);
        case StrategyKind::Adaptive:
            return std::make_unique<AdaptiveStrategy>(params.adaptive, toleranceDeg);
        case StrategyKind::Jacobian:
            return std::make_unique<JacobianStrategy>(params.jacobian, toleranceDeg);
    }
    return nullptr;
}

}  // namespace vrcm
