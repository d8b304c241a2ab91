#include "control/search/SearchStrategy.h"

#include "control/search/CoordinateSearch.h"
#include "control/search/JacobianStrategy.h"

namespace vrcm {

std::unique_ptr<SearchStrategy> makeStrategy(const RunParameters& params, double toleranceDeg) {
    switch (params.strategy) {
        case StrategyKind::Fixed:
            return std::make_unique<CoordinateSearch>(
                StepLaw::constant(params.fixed.incrementDeg, params.fixed.halvings), toleranceDeg);
        case StrategyKind::Adaptive:
            return std::make_unique<CoordinateSearch>(StepLaw::adaptive(params.adaptive), toleranceDeg);
        case StrategyKind::Jacobian:
            return std::make_unique<JacobianStrategy>(params.jacobian, toleranceDeg);
    }
    return nullptr;
}

}  // namespace vrcm
