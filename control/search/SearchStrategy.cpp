#include "control/search/SearchStrategy.h"

#include "control/search/AdaptiveStrategy.h"
#include "control/search/FixedStrategy.h"
#include "control/search/JacobianStrategy.h"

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
