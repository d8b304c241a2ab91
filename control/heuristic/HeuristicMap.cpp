#include "control/heuristic/HeuristicMap.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vrcm {

std::vector<double> axisByCount(double from, double to, int n) {
    std::vector<double> v;
    if (n == 1) v.push_back(from);
    for (int i = 0; n > 1 && i < n; ++i) v.push_back(from + (to - from) * i / (n - 1));
    return v;
}

std::vector<double> axisByStep(double from, double step, int n) {
    std::vector<double> v;
    for (int i = 0; i < n; ++i) v.push_back(from + i * step);
    return v;
}

HeuristicMap heuristicMap(const NeedleAtAngles& needle, const Plan& plan, const HeuristicMapSpec& spec,
                          const std::vector<double>& alphaDeg, const std::vector<double>& betaDeg) {
    HeuristicMap m;
    m.alphaDeg = alphaDeg;
    m.betaDeg = betaDeg;
    const std::size_t size = alphaDeg.size() * betaDeg.size();
    m.values.reserve(size);
    m.wrongWay.reserve(size);
    m.tipToEntryMm.reserve(size);
    // Only the distance metric depends on where the tip is.
    const bool placeTip = spec.kind == HeuristicKind::Distance;
    Vector3d shift = Vector3d::Zero();
    if (placeTip && spec.tip == TipHeld::StageFixed)
        shift = plan.entryMm - needle(spec.startAlphaDeg, spec.startBetaDeg).tipMm;
    for (double b : betaDeg) {
        for (double a : alphaDeg) {
            NeedleMeasurement n = needle(a, b);
            if (placeTip && spec.tip == TipHeld::AtEntry) {
                n.baseMm = plan.entryMm + (n.baseMm - n.tipMm);
                n.tipMm = plan.entryMm;
            } else if (placeTip) {
                n.tipMm = n.tipMm + shift;
                n.baseMm = n.baseMm + shift;
            }
            double v = 0.0;
            if (spec.kind == HeuristicKind::Distance)
                v = needleLineToTargetDistance(n, plan);
            else
                v = spec.raw ? crossProductRaw(n, plan) : crossProductNormalised(n, plan);
            m.values.push_back(v);
            m.wrongWay.push_back(isWrongWay(spec.kind, n, plan) ? 1 : 0);
            m.tipToEntryMm.push_back(tipToEntryDistance(n, plan));
        }
    }
    return m;
}

std::vector<MapMinimum> localMinima(const HeuristicMap& m, bool periodic, double fraction,
                                    std::size_t maxCount) {
    std::vector<MapMinimum> minima;
    const int na = m.nAlpha(), nb = m.nBeta();
    if (na == 0 || nb == 0) return minima;
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (double v : m.values) lo = std::min(lo, v), hi = std::max(hi, v);
    // Periodic: the last row and column repeat the first (+-180 deg) and are not candidates.
    const int ea = periodic ? na - 1 : na, eb = periodic ? nb - 1 : nb;
    for (int ib = 0; ib < eb; ++ib)
        for (int ia = 0; ia < ea; ++ia) {
            const double v = m.at(ia, ib);
            bool isMin = true;
            for (int db = -1; db <= 1 && isMin; ++db)
                for (int da = -1; da <= 1; ++da) {
                    if (!da && !db) continue;
                    int ja = ia + da, jb = ib + db;
                    if (periodic) {
                        ja = (ja + ea) % ea;
                        jb = (jb + eb) % eb;
                    } else if (ja < 0 || jb < 0 || ja >= na || jb >= nb) {
                        continue;
                    }
                    if (m.at(ja, jb) < v) {
                        isMin = false;
                        break;
                    }
                }
            if (isMin && v <= lo + fraction * (hi - lo))
                minima.push_back({m.alphaDeg[static_cast<std::size_t>(ia)], m.betaDeg[static_cast<std::size_t>(ib)], v,
                                  m.wrongWay[static_cast<std::size_t>(ib) * m.alphaDeg.size() + ia] != 0});
        }
    std::sort(minima.begin(), minima.end(), [](const MapMinimum& x, const MapMinimum& y) { return x.value < y.value; });
    if (minima.size() > maxCount) minima.resize(maxCount);
    return minima;
}

std::vector<MapMinimum> sweepMinima(const HeuristicMap& m, int row, bool periodic) {
    std::vector<MapMinimum> minima;
    const int na = m.nAlpha();
    if (row < 0 || row >= m.nBeta() || na == 0) return minima;
    const int n = periodic ? na - 1 : na;  // the repeated last point is not a candidate
    if (n <= 0) return minima;
    auto value = [&](int i) {
        if (periodic) i = (i % n + n) % n;
        return m.at(i, row);
    };
    auto inside = [&](int i) { return periodic || (i >= 0 && i < n); };
    for (int i = 0; i < n; ++i) {
        const double v = value(i);
        // A flat run counts once, at its first point: skip a point equal to its predecessor.
        if (inside(i - 1) && value(i - 1) == v) continue;
        int j = i + 1;
        while (inside(j) && j < i + n && value(j) == v) ++j;  // end of the flat run
        const bool leftHigher = !inside(i - 1) || value(i - 1) > v;
        const bool rightHigher = !inside(j) || j >= i + n || value(j) > v;
        if (leftHigher && rightHigher && (inside(i - 1) || inside(j)))
            minima.push_back(
                {m.alphaDeg[static_cast<std::size_t>(i)], m.betaDeg[static_cast<std::size_t>(row)],
                 v, m.wrongWay[static_cast<std::size_t>(row) * m.alphaDeg.size() + i] != 0});
    }
    return minima;
}

MapMinimum lowestRightWay(const std::vector<MapMinimum>& minima) {
    MapMinimum best;
    best.value = std::numeric_limits<double>::quiet_NaN();
    for (const MapMinimum& x : minima)
        if (!x.wrongWay && !(x.value >= best.value)) best = x;
    return best;
}

}  // namespace vrcm
