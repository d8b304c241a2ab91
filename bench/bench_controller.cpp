// Speed of the controller (figures for the README; never asserted in tests):
// - BM_ControllerStep: the workflow's own compute per step (Workflow::step only; the analytic
//   robot that answers it is not timed), Hybrid + jacobian and Virtual RCM + fixed;
// - BM_Heuristic: one heuristic evaluation with its error propagation;
// - BM_MonteCarloHybrid: 1000 Hybrid runs of a scenario on ONE thread, end to end (simulated
//   world, tracker sampling, calibrations when "simulate"), as `vrcm montecarlo` does them.
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>

#include "control/heuristic/Heuristic.h"
#include "control/workflow/PlacementWorkflow.h"
#include "devices/files/ScenarioFile.h"
#include "devices/studies/Study.h"
#include "tests/control/workflow/test_workflow_model.h"

using namespace vrcm;

namespace {

void BM_ControllerStep(benchmark::State& state) {
    const WorkflowKind wk = state.range(0) == 0 ? WorkflowKind::Hybrid : WorkflowKind::VirtualRcm;
    const StrategyName sk(state.range(0) == 0 ? "jacobian" : "fixed");
    std::mt19937_64 rng(3);
    long steps = 0;
    for (auto _ : state) {
        test::ModelRobot w;
        Plan plan;
        test::randomGeometry(rng, w, plan, 10.0, 60.0);
        RunParameters p;
        p.workflow = wk;
        p.strategy = sk;
        std::unique_ptr<Workflow> wf = makeWorkflow(plan, w.idealKnowledge(), p);
        double seconds = 0.0;
        WorkflowOutcome o = WorkflowOutcome::start();
        for (;;) {
            const auto a = std::chrono::steady_clock::now();
            const WorkflowRequest q = wf->step(o);
            seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
            ++steps;
            if (q.kind == RequestKind::Finished) break;
            o = test::answerExactly(w, q);
        }
        state.SetIterationTime(seconds);
    }
    state.counters["us_per_step"] = benchmark::Counter(
        static_cast<double>(steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert,
        benchmark::Counter::OneK::kIs1000);
    state.counters["steps_per_run"] = static_cast<double>(steps) / static_cast<double>(state.iterations());
    state.SetLabel(std::string(toString(wk)) + "/" + toString(sk));
}
BENCHMARK(BM_ControllerStep)->Arg(0)->Arg(1)->UseManualTime()->Unit(benchmark::kMicrosecond);

void BM_Heuristic(benchmark::State& state) {
    Plan plan;
    plan.entryMm = Vector3d(1, 2, 3);
    plan.targetMm = Vector3d(10, -20, -70);
    ControllerKnowledge k;
    k.tipInSensorMm = Vector3d(5, 5, -60);
    k.baseInSensorMm = Vector3d(5, 5, 40);
    const Pose s = makePose(rotationFromAxisAngleDeg(Vector3d(1, 2, 3), 30), Vector3d(4, 5, 6));
    const HeuristicKind h = state.range(0) == 0 ? HeuristicKind::Cross : HeuristicKind::Distance;
    for (auto _ : state) benchmark::DoNotOptimize(evaluateHeuristic(h, s, plan, k, 0.2, 0.05));
    state.SetLabel(toString(h));
}
BENCHMARK(BM_Heuristic)->Arg(0)->Arg(1)->Unit(benchmark::kNanosecond);

void BM_MonteCarloHybrid(benchmark::State& state) {
    const Scenario sc = loadScenario(state.range(0) == 0 ? "default" : "table1-set3");
    const CalibrationMode cal = state.range(1) == 0 ? CalibrationMode::Ideal : CalibrationMode::Simulate;
    RunParameters p;  // hybrid + jacobian + cross
    int ok = 0;
    for (auto _ : state) {
        const MonteCarloResult m = runMonteCarlo(sc, p, cal, 1000, 1, 1);
        ok = m.ok;
        benchmark::DoNotOptimize(m.angleErrorDeg.median);
    }
    state.counters["runs_ok"] = ok;
    state.SetLabel(sc.name + ", calibration " + toString(cal) + ", 1000 trials, 1 thread");
}
BENCHMARK(BM_MonteCarloHybrid)
    ->Args({0, 0})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
