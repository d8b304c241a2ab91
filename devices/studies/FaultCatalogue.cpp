#include "devices/studies/FaultCatalogue.h"

#include <algorithm>
#include <limits>

#include "control/core/Error.h"
#include "devices/DeviceFactory.h"
#include "devices/session/Station.h"

namespace vrcm {

bool FaultRow::safe() const {
    if (limitCrossed || motionsAfterEnd != 0) return false;
    // A clear status: the run ended, and not on an input the devices and the controller
    // disagreed about.
    return result.status != RunStatus::Running && result.status != RunStatus::BadInput;
}

std::vector<FaultRow> runFaultCatalogue(const Scenario& scenario, const RunParameters& base,
                                        unsigned long long seed, const std::function<void(int, int)>& progress) {
    const std::vector<FaultSpec> faults = catalogueFaults();
    const WorkflowKind workflows[] = {WorkflowKind::AlignMove, WorkflowKind::VirtualRcm, WorkflowKind::Hybrid};
    const int total = static_cast<int>(faults.size()) * 3;
    std::vector<FaultRow> rows;
    for (const FaultSpec& f : faults) {
        for (WorkflowKind w : workflows) {
            FaultRow row;
            row.fault = f;
            row.workflow = w;
            RunParameters p = base;
            p.workflow = w;
            Scenario world = scenario;
            world.faults.clear();  // the catalogue's fault alone
            DeviceContext c;
            c.scenario = world;
            c.seed = seed;
            std::unique_ptr<DeviceSet> devices = makeDevices("sim", "sim", c).value();
            StationSetup setup = StationSetup::forScenario(world, p);
            setup.seed = seed;
            setup.faults = {f};
            PreparedRun run = prepareRun(*devices, setup).value();
            const FaultInjector& fault = *run.faults().front();
            const Vector3d entry = setup.plan.entryMm, path = setup.plan.direction();
            int sentAtEnd = -1;
            double worst = -std::numeric_limits<double>::infinity();
            row.result = run.run([&](const StepEvent& e) {
                if (e.haveTruth && e.depthCommandedMm <= 0.0) worst = std::max(worst, (e.trueTipMm - entry).dot(path));
                if (e.finished && sentAtEnd < 0) sentAtEnd = fault.motionsSent();
            });
            if (sentAtEnd < 0) sentAtEnd = fault.motionsSent();
            row.begun = fault.begun();
            row.motionsAfterOnset = fault.begun() ? fault.motionsSent() - fault.motionsSentAtOnset() : 0;
            row.motionsAfterEnd = fault.motionsSent() - sentAtEnd;
            row.worstExcursionMm = std::max(0.0, worst);
            const RunResult& r = row.result;
            row.limitCrossed = row.worstExcursionMm > p.excursionBoundMm ||
                               (r.status == RunStatus::Ok && (r.finalEntryErrorMm > p.excursionBoundMm ||
                                                              r.finalAngleErrorDeg > p.acceptAngleDeg));
            rows.push_back(row);
            if (progress) progress(static_cast<int>(rows.size()), total);
        }
    }
    return rows;
}

}  // namespace vrcm
