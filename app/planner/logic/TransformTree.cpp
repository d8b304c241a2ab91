#include "app/planner/logic/TransformTree.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vrcm {

namespace {

std::string fmt(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals,
                  std::abs(v) < 0.5 * std::pow(10.0, -decimals) ? 0.0 : v);
    return buf;
}

std::string provenance(const std::string& from, std::optional<double> quality, const char* what) {
    std::string s = from.empty() ? "calibrated here" : from;
    if (quality) s += ", " + std::string(what) + " " + fmt(*quality, 2);
    return s;
}

}  // namespace

std::vector<TransformNode> transformTree(const TransformInputs& in) {
    std::vector<TransformNode> nodes;
    nodes.push_back({"Tracker", "", "The tracker's frame: the world the 3D view draws in (mm).",
                     Eigen::Matrix4d::Identity(), "root"});

    TransformNode sensor{"NeedleToTracker", "Tracker",
                         "The live sensor pose: the needle holder's sensor frame to the tracker's "
                         "(the tracker's last reading).",
                         std::nullopt, ""};
    if (!in.trackerConnected && !in.sensor) {
        sensor.status = "no tracker connected";
    } else if (!in.sensor) {
        sensor.status = "no reading yet";
    } else if (in.sensor->status != ToolStatus::Ok) {
        sensor.status = std::string("tracker reports ") + toString(in.sensor->status) + ": no pose";
    } else {
        sensor.matrix = in.sensor->sensorToTracker.matrix();
        sensor.status = "live: OK, device time " + fmt(in.sensor->acquiredAtS, 2) + " s";
    }
    nodes.push_back(sensor);

    const CalibrationStore* cal = in.calibration;
    if (cal && cal->tip) {
        Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
        m.block<3, 1>(0, 3) = *cal->tip;
        std::string status = "accepted: " + provenance(cal->tipFrom, cal->pivotRmsMm, "RMS (mm)");
        if (cal->axis)
            status += "; needle axis (spin) in the sensor frame (" + fmt(cal->axis->x(), 3) + ", " +
                      fmt(cal->axis->y(), 3) + ", " + fmt(cal->axis->z(), 3) + ")";
        nodes.push_back({"NeedleTipToNeedle", "NeedleToTracker",
                         "Tool tip calibration (pivot): the needle tip in the sensor frame "
                         "(translation only).",
                         m, status});
    }
    if (cal && cal->stage) {
        Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
        m.block<3, 3>(0, 0) = cal->stage->matrix;
        nodes.push_back(
            {"StageToTracker", "Tracker",
             "Stage calibration: tracker mm per commanded stage mm (its columns are "
             "the stage axes; directions and scale, no origin).",
             m,
             "accepted: " + provenance(cal->stageFrom, cal->stageResidualMm, "residual RMS (mm)")});
    }
    if (in.idealCalibration)
        nodes.front().status = "root; runs use the simulator's ideal calibration";
    if (in.registration) {
        nodes.push_back({"ImageToTracker", "Tracker",
                         "The registration: image RAS to the tracker's frame, from 3D Slicer.",
                         in.registration->imageToTracker.matrix(),
                         "from " + in.registration->source});
    }
    return nodes;
}

std::string matrixText(const Eigen::Matrix4d& m, int decimals) {
    std::string cells[4][4];
    std::size_t width[4] = {1, 1, 1, 1};  // per column
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
            cells[r][c] = fmt(m(r, c), decimals);
            width[c] = std::max(width[c], cells[r][c].size());
        }
    std::string out;
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) {
            if (c > 0) out += "  ";
            out += std::string(width[c] - cells[r][c].size(), ' ') + cells[r][c];
        }
        if (r < 3) out += "\n";
    }
    return out;
}

}  // namespace vrcm
