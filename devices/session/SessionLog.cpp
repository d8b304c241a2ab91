// The session log's writer and reader (docs/session-log.md is the schema they implement).
#include "devices/session/SessionLog.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>
#include <zlib.h>

#include "control/core/Text.h"
#include "devices/files/ScenarioFile.h"
#include "devices/session/Station.h"

namespace vrcm {

namespace {

using Json = nlohmann::ordered_json;

const double kNaN = std::numeric_limits<double>::quiet_NaN();

bool endsWith(const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// ---- JSON forms (the schema's, docs/session-log.md "Values") ------------------------------

// A number, or null when it is not finite (JSON has no NaN).
Json num(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json vec(const Vector3d& v) { return Json::array({num(v.x()), num(v.y()), num(v.z())}); }

// Exact pose: the 3x4 [R | t] row by row (12 numbers, each as the shortest text that reads back
// to the same double: decisions are replayed from these).
Json pose12(const Pose& p) {
    Json a = Json::array();
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) a.push_back(num(p.linear()(r, c)));
        a.push_back(num(p.translation()(r)));
    }
    return a;
}

double rounded(double v, double scale) { return std::round(v * scale) / scale; }

// Compact pose of a tracker sample: translation (mm, to 1e-6) and unit quaternion w x y z (to
// 1e-9, about 1e-7 degrees): far below any tracker's noise, a third of the exact form's size.
Json pose7(const Pose& p) {
    Eigen::Quaterniond qn(p.linear());
    qn.normalize();
    if (qn.w() < 0) qn.coeffs() *= -1.0;
    const Vector3d t = p.translation();
    return Json::array({rounded(t.x(), 1e6), rounded(t.y(), 1e6), rounded(t.z(), 1e6), rounded(qn.w(), 1e9),
                        rounded(qn.x(), 1e9), rounded(qn.y(), 1e9), rounded(qn.z(), 1e9)});
}

Json matrixRows(const Matrix3d& m) {
    Json rows = Json::array();
    for (int r = 0; r < 3; ++r) rows.push_back(Json::array({num(m(r, 0)), num(m(r, 1)), num(m(r, 2))}));
    return rows;
}

Json steps(const StepCounts& s) {
    return Json{{"rotation", s.rotation},          {"translation", s.translation}, {"insertion", s.insertion},
                {"coarse_rotation", s.coarseRotation}, {"readings", s.readings},   {"samples", s.samples}};
}

Json joints(const JointValues& j) {
    return Json{{"stage_mm", vec(j.stageMm)}, {"alpha_deg", num(j.alphaDeg)}, {"beta_deg", num(j.betaDeg)},
                {"depth_mm", num(j.depthMm)}};
}

// A request as the replay compares it: kind and what the kind commands.
Json request(const WorkflowRequest& q) {
    Json j{{"kind", toString(q.kind)}};
    switch (q.kind) {
        case RequestKind::ReadTracker:
            j["samples"] = q.samples;
            j["min_samples"] = q.minSamples;
            j["target_std_err_deg"] = num(q.targetStdErrDeg);
            j["target_std_err_mm"] = num(q.targetStdErrMm);
            j["timeout_s"] = num(q.timeoutS);
            break;
        case RequestKind::MoveStage: j["dq_mm"] = vec(q.dqMm); break;
        case RequestKind::Rotate:
            j["d_alpha_deg"] = num(q.dAlphaDeg);
            j["d_beta_deg"] = num(q.dBetaDeg);
            break;
        case RequestKind::Insert: j["d_depth_mm"] = num(q.dDepthMm); break;
        case RequestKind::Finished:
            j["status"] = toString(q.status);
            j["converged"] = q.converged;
            j["message"] = q.message;
            break;
    }
    return j;
}

Json provenanceFields(Json j, const CalibrationProvenance& p) {
    if (!p.createdUtc.empty()) j["created_utc"] = p.createdUtc;
    if (!p.method.empty()) j["method"] = p.method;
    if (!p.devices.empty()) j["devices"] = p.devices;
    if (p.pivotRmsErrorMm) j["pivot_rms_error_mm"] = num(*p.pivotRmsErrorMm);
    if (p.spinErrorDeg) j["spin_error_deg"] = num(*p.spinErrorDeg);
    if (p.stageResidualRmsMm) j["stage_residual_rms_mm"] = num(*p.stageResidualRmsMm);
    return j;
}

// ---- reading helpers: every failure names the line and field ------------------------------

[[noreturn]] void bad(const std::string& where, const std::string& what) {
    throw Failure(ErrorKind::BadInput, where + ": " + what);
}

double rnum(const Json& j, const char* key, const std::string& where, bool required = true) {
    const auto it = j.find(key);
    if (it == j.end()) {
        if (required) bad(where, std::string("'") + key + "' is missing");
        return kNaN;
    }
    if (it->is_null()) return kNaN;
    if (!it->is_number()) bad(where, std::string("'") + key + "' is not a number");
    return it->get<double>();
}

int rint(const Json& j, const char* key, const std::string& where, int fallback = 0) {
    const auto it = j.find(key);
    if (it == j.end()) return fallback;
    if (!it->is_number_integer()) bad(where, std::string("'") + key + "' is not an integer");
    return it->get<int>();
}

std::string rstr(const Json& j, const char* key, const std::string& where, bool required = false) {
    const auto it = j.find(key);
    if (it == j.end() || it->is_null()) {
        if (required) bad(where, std::string("'") + key + "' is missing");
        return {};
    }
    if (!it->is_string()) bad(where, std::string("'") + key + "' is not a string");
    return it->get<std::string>();
}

bool rbool(const Json& j, const char* key, const std::string& where, bool fallback = false) {
    const auto it = j.find(key);
    if (it == j.end()) return fallback;
    if (!it->is_boolean()) bad(where, std::string("'") + key + "' is not true or false");
    return it->get<bool>();
}

std::optional<double> ropt(const Json& j, const char* key, const std::string& where) {
    if (!j.contains(key)) return std::nullopt;
    return rnum(j, key, where);
}

double element(const Json& a, std::size_t i, const std::string& where, const char* key) {
    if (a[i].is_null()) return kNaN;
    if (!a[i].is_number()) bad(where, std::string("'") + key + "' holds a non-number");
    return a[i].get<double>();
}

const Json& rarray(const Json& j, const char* key, std::size_t n, const std::string& where) {
    const auto it = j.find(key);
    if (it == j.end()) bad(where, std::string("'") + key + "' is missing");
    if (!it->is_array() || it->size() != n)
        bad(where, std::string("'") + key + "' is not an array of " + std::to_string(n) + " numbers");
    return *it;
}

Vector3d rvec(const Json& j, const char* key, const std::string& where) {
    const Json& a = rarray(j, key, 3, where);
    return {element(a, 0, where, key), element(a, 1, where, key), element(a, 2, where, key)};
}

Pose rpose12(const Json& j, const char* key, const std::string& where) {
    const Json& a = rarray(j, key, 12, where);
    Pose p = Pose::Identity();
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) p.linear()(r, c) = element(a, static_cast<std::size_t>(4 * r + c), where, key);
        p.translation()(r) = element(a, static_cast<std::size_t>(4 * r + 3), where, key);
    }
    return p;
}

Pose rpose7(const Json& j, const char* key, const std::string& where) {
    const Json& a = rarray(j, key, 7, where);
    double v[7];
    for (std::size_t i = 0; i < 7; ++i) v[i] = element(a, i, where, key);
    Eigen::Quaterniond qn(v[3], v[4], v[5], v[6]);
    if (!(qn.norm() > 0.5)) bad(where, std::string("'") + key + "' holds no unit quaternion");
    qn.normalize();
    Pose p = Pose::Identity();
    p.linear() = qn.toRotationMatrix();
    p.translation() = Vector3d(v[0], v[1], v[2]);
    return p;
}

Matrix3d rmatrix(const Json& j, const char* key, const std::string& where) {
    const Json& rows = rarray(j, key, 3, where);
    Matrix3d m;
    for (int r = 0; r < 3; ++r) {
        const Json& row = rows[static_cast<std::size_t>(r)];
        if (!row.is_array() || row.size() != 3) bad(where, std::string("'") + key + "' is not 3 rows of 3 numbers");
        for (int c = 0; c < 3; ++c) m(r, c) = element(row, static_cast<std::size_t>(c), where, key);
    }
    return m;
}

const Json& robj(const Json& j, const char* key, const std::string& where) {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_object()) bad(where, std::string("'") + key + "' is not an object");
    return *it;
}

StepCounts rsteps(const Json& j, const std::string& where) {
    StepCounts s;
    s.rotation = rint(j, "rotation", where);
    s.translation = rint(j, "translation", where);
    s.insertion = rint(j, "insertion", where);
    s.coarseRotation = rint(j, "coarse_rotation", where);
    s.readings = rint(j, "readings", where);
    s.samples = rint(j, "samples", where);
    return s;
}

JointValues rjoints(const Json& j, const std::string& where) {
    JointValues v;
    v.stageMm = rvec(j, "stage_mm", where);
    v.alphaDeg = rnum(j, "alpha_deg", where);
    v.betaDeg = rnum(j, "beta_deg", where);
    v.depthMm = rnum(j, "depth_mm", where);
    return v;
}

RunStatus rstatus(const Json& j, const char* key, const std::string& where) {
    const std::string s = rstr(j, key, where, true);
    for (RunStatus st : {RunStatus::Running, RunStatus::Ok, RunStatus::NotConverged, RunStatus::TrackerLost,
                         RunStatus::Limit, RunStatus::NotEnabled, RunStatus::Fault, RunStatus::Stopped,
                         RunStatus::Estop, RunStatus::BadInput, RunStatus::CalibrationFailed,
                         RunStatus::TrackerFrozen, RunStatus::TrackerJump, RunStatus::MotionMismatch,
                         RunStatus::TrackerInvalid})
        if (s == toString(st)) return st;
    bad(where, "'" + std::string(key) + "' is an unknown status '" + s + "'");
}

RequestKind rkind(const std::string& s, const std::string& where) {
    for (RequestKind k : {RequestKind::ReadTracker, RequestKind::MoveStage, RequestKind::Rotate, RequestKind::Insert,
                          RequestKind::Finished})
        if (s == toString(k)) return k;
    bad(where, "unknown request kind '" + s + "'");
}

WorkflowRequest rrequest(const Json& j, const std::string& where) {
    WorkflowRequest q;
    q.kind = rkind(rstr(j, "kind", where, true), where);
    switch (q.kind) {
        case RequestKind::ReadTracker:
            q.samples = rint(j, "samples", where, 1);
            q.minSamples = rint(j, "min_samples", where, 1);
            q.targetStdErrDeg = rnum(j, "target_std_err_deg", where);
            q.targetStdErrMm = rnum(j, "target_std_err_mm", where);
            q.timeoutS = rnum(j, "timeout_s", where);
            break;
        case RequestKind::MoveStage: q.dqMm = rvec(j, "dq_mm", where); break;
        case RequestKind::Rotate:
            q.dAlphaDeg = rnum(j, "d_alpha_deg", where);
            q.dBetaDeg = rnum(j, "d_beta_deg", where);
            break;
        case RequestKind::Insert: q.dDepthMm = rnum(j, "d_depth_mm", where); break;
        case RequestKind::Finished:
            q.status = rstatus(j, "status", where);
            q.converged = rbool(j, "converged", where);
            q.message = rstr(j, "message", where);
            break;
    }
    return q;
}

ToolStatus rtoolStatus(const std::string& s, const std::string& where) {
    for (ToolStatus t : {ToolStatus::Ok, ToolStatus::Missing, ToolStatus::OutOfView, ToolStatus::OutOfVolume,
                         ToolStatus::Invalid})
        if (s == toString(t)) return t;
    bad(where, "unknown tool status '" + s + "'");
}

MotionOutcome routcome(const std::string& s, const std::string& where) {
    for (MotionOutcome o : {MotionOutcome::Completed, MotionOutcome::RefusedLimit, MotionOutcome::RefusedNotEnabled,
                            MotionOutcome::RefusedFault, MotionOutcome::Stopped})
        if (s == toString(o)) return o;
    bad(where, "unknown motion outcome '" + s + "'");
}

SampleUse ruse(const std::string& s, const std::string& where) {
    for (SampleUse u : {SampleUse::Used, SampleUse::NotOk, SampleUse::Stale, SampleUse::NonFinite})
        if (s == toString(u)) return u;
    bad(where, "unknown sample use '" + s + "'");
}

// ---- files: plain or gzip, read whole; a gzip stream cut short yields what it holds ----

std::string inflateTolerant(const std::string& bytes, bool& cut) {
    z_stream z{};
    if (inflateInit2(&z, 16 + MAX_WBITS) != Z_OK) throw Failure(ErrorKind::Io, "zlib: cannot start inflating");
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
    z.avail_in = static_cast<uInt>(bytes.size());
    std::string out;
    char buf[65536];
    int rc = Z_OK;
    do {
        z.next_out = reinterpret_cast<Bytef*>(buf);
        z.avail_out = sizeof buf;
        rc = inflate(&z, Z_NO_FLUSH);
        out.append(buf, sizeof buf - z.avail_out);
        if (rc == Z_STREAM_END && z.avail_in > 0) {  // concatenated gzip members
            inflateReset(&z);
            rc = Z_OK;
        }
    } while (rc == Z_OK && (z.avail_in > 0 || z.avail_out == 0));
    inflateEnd(&z);
    cut = rc != Z_STREAM_END;
    return out;
}

}  // namespace

// ---- observer helpers ------------------------------------------------------------------

const char* toString(SampleUse u) {
    switch (u) {
        case SampleUse::Used: return "used";
        case SampleUse::NotOk: return "not-ok";
        case SampleUse::Stale: return "stale";
        case SampleUse::NonFinite: return "non-finite";
    }
    return "?";
}

const char* toString(OperatorAction a) {
    switch (a) {
        case OperatorAction::Pause: return "pause";
        case OperatorAction::Resume: return "resume";
        case OperatorAction::Stop: return "stop";
        case OperatorAction::EmergencyStop: return "estop";
        case OperatorAction::InsertionConfirmed: return "insertion-confirmed";
        case OperatorAction::InsertionDeclined: return "insertion-declined";
    }
    return "?";
}

std::optional<OperatorAction> operatorActionFromString(const std::string& s) {
    for (OperatorAction a : {OperatorAction::Pause, OperatorAction::Resume, OperatorAction::Stop,
                             OperatorAction::EmergencyStop, OperatorAction::InsertionConfirmed,
                             OperatorAction::InsertionDeclined})
        if (s == toString(a)) return a;
    return std::nullopt;
}

std::string requestJson(const WorkflowRequest& q) { return request(q).dump(); }

std::string runResultJson(const RunResult& r) {
    Json j;
    j["scenario"] = r.scenario;
    j["workflow"] = toString(r.workflow);
    j["strategy"] = toString(r.strategy);
    j["status"] = toString(r.status);
    j["converged"] = r.converged;
    const auto f = [](double v) { return std::isfinite(v) ? v : 0.0; };
    j["initial"] = {{"angle_error_deg", f(r.initialAngleErrorDeg)},
                    {"target_displacement_mm", f(r.initialTargetDisplacementMm)}};
    j["steps"] = {{"rotation", r.steps.rotation}, {"translation", r.steps.translation}, {"insertion", r.steps.insertion}};
    j["final"] = {{"angle_error_deg", f(r.finalAngleErrorDeg)},
                  {"entry_error_mm", f(r.finalEntryErrorMm)},
                  {"target_displacement_mm", f(r.finalTargetDisplacementMm)}};
    j["sim_time_s"] = f(r.simTimeS);
    j["compute_time_ms"] = f(r.computeTimeMs);
    return j.dump();
}

// ---- the writer -------------------------------------------------------------------------

struct SessionRecorder::Writer {
    std::FILE* file = nullptr;
    bool gzip = false;
    z_stream z{};
    long long bytes = 0;

    ~Writer() { close(); }

    bool put(const char* data, std::size_t n) {
        if (std::fwrite(data, 1, n, file) != n) return false;
        bytes += static_cast<long long>(n);
        return true;
    }

    // One line, on disk before it returns (as far as the C library and the kernel go).
    bool line(const std::string& text) {
        if (!file) return false;
        if (!gzip) {
            if (!put(text.data(), text.size()) || !put("\n", 1)) return false;
        } else {
            std::string in = text + "\n";
            z.next_in = reinterpret_cast<Bytef*>(in.data());
            z.avail_in = static_cast<uInt>(in.size());
            if (!pump(Z_SYNC_FLUSH)) return false;
        }
        return std::fflush(file) == 0;
    }

    bool pump(int flush) {
        char buf[16384];
        int rc = Z_OK;
        do {
            z.next_out = reinterpret_cast<Bytef*>(buf);
            z.avail_out = sizeof buf;
            rc = deflate(&z, flush);
            if (rc == Z_STREAM_ERROR) return false;
            if (!put(buf, sizeof buf - z.avail_out)) return false;
        } while (z.avail_out == 0);
        return flush != Z_FINISH || rc == Z_STREAM_END;
    }

    bool close() {
        if (!file) return true;
        bool ok = true;
        if (gzip) {
            ok = pump(Z_FINISH);
            deflateEnd(&z);
        }
        ok = std::fclose(file) == 0 && ok;
        file = nullptr;
        return ok;
    }
};

Result<std::unique_ptr<SessionRecorder>> SessionRecorder::open(const std::string& path, const SessionLogContext& context) {
    if (path.empty()) return Error{ErrorKind::BadInput, "session log: no file name"};
    auto w = std::make_unique<Writer>();
    const std::string tmp = path + ".recording";
    w->file = std::fopen(tmp.c_str(), "wb");
    if (!w->file) return Error{ErrorKind::Io, "cannot write session log '" + path + "'"};
    if (endsWith(path, ".gz")) {
        w->gzip = true;
        if (deflateInit2(&w->z, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
            std::fclose(w->file);
            w->file = nullptr;
            std::remove(tmp.c_str());
            return Error{ErrorKind::Io, "cannot compress session log '" + path + "'"};
        }
    }
    std::unique_ptr<SessionRecorder> r(new SessionRecorder(path, std::move(w), context));
    Json h;
    h["schema"] = kSessionLogSchema;
    h["version"] = std::to_string(kSessionLogMajor) + "." + std::to_string(kSessionLogMinor);
    h["created_utc"] = utcTimestamp();
    h["program"] = context.program;
    h["program_version"] = context.version;
    r->write("session", h.dump());
    if (context.scenario) {
        Json s;
        s["name"] = context.scenario->name;
        s["scenario"] = Json::parse(scenarioToJson(*context.scenario));
        r->write("scenario", s.dump());
    }
    if (!r->status_) {
        Error e = r->status_.error();
        r->abandon();
        return e;
    }
    return r;
}

SessionRecorder::SessionRecorder(std::string path, std::unique_ptr<Writer> writer, SessionLogContext context)
    : path_(std::move(path)), context_(std::move(context)), writer_(std::move(writer)) {}

SessionRecorder::~SessionRecorder() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (writer_) writer_->close();
}

long long SessionRecorder::events() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return seq_;
}

long long SessionRecorder::bytes() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return writer_ ? writer_->bytes : 0;
}

Status SessionRecorder::status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return status_;
}

Status SessionRecorder::commit() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!writer_) return status_;
    const bool closed = writer_->close();
    writer_.reset();
    if (status_ && !closed) status_ = Status::failure(ErrorKind::Io, "cannot write session log '" + path_ + "'");
    if (!status_) return status_;
    if (std::rename(recordingPath().c_str(), path_.c_str()) != 0)
        status_ = Status::failure(ErrorKind::Io, "cannot rename '" + recordingPath() + "' to '" + path_ + "'");
    return status_;
}

void SessionRecorder::abandon() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (writer_) writer_->close();
    writer_.reset();
    std::remove(recordingPath().c_str());
}

// `fields` is a JSON object's text; "type" and "seq" go first so a reader sees them at once.
void SessionRecorder::write(const std::string& type, const std::string& fields) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!writer_ || !status_) return;
    std::string line = "{\"type\":" + Json(type).dump() + ",\"seq\":" + std::to_string(seq_);
    if (fields.size() > 2) line += "," + fields.substr(1, fields.size() - 2);
    line += "}";
    if (!writer_->line(line)) {
        status_ = Status::failure(ErrorKind::Io, "cannot write session log '" + path_ + "' (event " +
                                                     std::to_string(seq_) + ")");
        return;
    }
    ++seq_;
}

void SessionRecorder::onDevices(const SessionDevices& d) {
    Json j;
    j["tracker_url"] = d.trackerUrl;
    j["robot_url"] = d.robotUrl;
    j["description"] = d.description;
    j["truth"] = d.truth;
    j["clock"] = d.clock;
    if (d.simulator)
        j["simulator"] = {{"scenario", d.simulator->scenario},
                          {"scenario_hash", d.simulator->scenarioHash},
                          {"seed", d.simulator->seed}};
    write("devices", j.dump());
}

void SessionRecorder::onPlan(const Plan& plan) {
    Json p;
    p["entry_mm"] = vec(plan.entryMm);
    p["target_mm"] = vec(plan.targetMm);
    p["depth_mm"] = num(plan.depthMm());
    if (const auto& reg = context_.registration) {
        Json r{{"image_to_tracker", pose12(reg->imageToTracker)}, {"fre_mm", num(reg->freMm)},
               {"fiducials", reg->fiducials}};
        if (reg->expectedTreMm) r["expected_tre_mm"] = num(*reg->expectedTreMm);
        if (!reg->source.empty()) r["source"] = reg->source;
        p["registration"] = r;
    }
    write("plan", p.dump());
}

void SessionRecorder::onParameters(const RunParameters& used, const RunParameters& requested) {
    Json q;
    q["workflow"] = toString(used.workflow);
    q["strategy"] = toString(used.strategy);
    q["heuristic"] = toString(used.heuristic);
    q["insert"] = used.insert;
    Json values = Json::object(), asked = Json::object();
    for (const ParameterInfo& info : runParameterInfo()) {
        const std::optional<double> v = getParameter(used, info.key);
        if (v) values[info.key] = num(*v);
        const std::optional<double> r = getParameter(requested, info.key);
        if (r && (!v || !(*r == *v))) asked[info.key] = num(*r);
    }
    q["values"] = values;
    if (!asked.empty()) q["requested"] = asked;
    write("parameters", q.dump());
}

void SessionRecorder::onCalibration(const CalibrationReport& rep) {
    Json j;
    j["source"] = rep.source.name();
    j["status"] = rep.ok() ? "ok" : "refused";
    if (!rep.ok()) j["reason"] = rep.status.message();
    if (rep.ok()) {
        const ToolCalibration& t = rep.calibration.tool;
        j["tool"] = {{"tip_in_sensor_mm", vec(t.tipInSensorMm)},
                     {"base_in_sensor_mm", vec(t.baseInSensorMm)},
                     {"axis_in_sensor", vec(t.axisInSensor())}};
        j["stage"] = {{"matrix", matrixRows(rep.calibration.stage.matrix)}};
    }
    // When, how and how well, as the calibration report knows it.
    CalibrationProvenance p;
    switch (rep.source.kind) {
        case CalibrationSource::Kind::File:
            if (rep.file) p = rep.file->provenance;
            break;
        case CalibrationSource::Kind::Given: p = rep.source.provenance; break;
        case CalibrationSource::Kind::Ideal:
            p.createdUtc = utcTimestamp();
            p.method = "ideal: the simulator's true tool transform and stage matrix";
            break;
        case CalibrationSource::Kind::Simulate:
            p.createdUtc = utcTimestamp();
            if (rep.procedures) {
                p.method = "pivot, spin and stage calibrations through the station (simulated person)";
                if (rep.procedures->pivot.fit.posesUsed > 0) p.pivotRmsErrorMm = rep.procedures->pivot.fit.rmsErrorMm;
                if (rep.procedures->spin.fit.posesUsed > 0) p.spinErrorDeg = rep.procedures->spin.fit.errorDeg;
                if (rep.procedures->stage.fit.stations > 0)
                    p.stageResidualRmsMm = rep.procedures->stage.fit.residualRmsMm;
            } else {
                p.method = "pivot, spin and stage calibrations in the simulator's own world";
            }
            break;
    }
    j = provenanceFields(j, p);
    j["sim_time_s"] = num(rep.simTimeS);
    write("calibration", j.dump());
}

void SessionRecorder::onStart(const SessionStart& s) {
    startS_ = s.timeS;
    Json j;
    j["t"] = num(s.timeS);
    if (s.haveTruth)
        j["truth"] = {{"initial_angle_error_deg", num(s.initialAngleErrorDeg)},
                      {"initial_target_displacement_mm", num(s.initialTargetDisplacementMm)},
                      {"tip_mm", vec(s.tipMm)},
                      {"direction", vec(s.direction)},
                      {"joints", joints(s.joints)}};
    write("start", j.dump());
}

void SessionRecorder::onSample(const TrackerSample& s, SampleUse use) {
    Json j;
    j["t"] = num(s.acquiredAtS);
    j["status"] = toString(s.status);
    j["use"] = toString(use);
    if (s.status == ToolStatus::Ok && s.sensorToTracker.matrix().allFinite()) j["pose"] = pose7(s.sensorToTracker);
    write("sample", j.dump());
}

void SessionRecorder::onReading(const TrackerReading& r, double timeS) {
    Json j;
    j["t"] = num(timeS);
    j["ok"] = r.ok;
    if (r.ok) {
        j["pose"] = pose12(r.sensorToTracker);
        j["samples_used"] = r.samplesUsed;
        j["position_std_err_mm"] = num(r.positionStdErrMm);
        j["rotation_std_err_deg"] = num(r.rotationStdErrDeg);
    }
    write("reading", j.dump());
}

void SessionRecorder::onMotion(const SessionMotion& m) {
    Json j;
    j["t"] = num(m.sentAtS);
    j["command"] = request(m.command);
    j["outcome"] = toString(m.result.outcome);
    if (!m.result.reason.empty()) j["reason"] = m.result.reason;
    if (!m.result.started) j["started"] = false;
    j["completed_at_s"] = num(m.result.completedAtS);
    write("motion", j.dump());
}

void SessionRecorder::onDecision(const SessionDecision& d) {
    Json j;
    j["n"] = d.number;
    j["t"] = num(d.timeS);
    j["phase"] = d.progress.phase;
    j["request"] = request(d.request);
    j["heuristic"] = toString(d.progress.heuristic);
    j["heuristic_value"] = num(d.progress.heuristicValue);
    j["compute_ms"] = num(d.computeMs);
    write("decision", j.dump());
}

void SessionRecorder::onStep(const StepEvent& e, const JointValues* trueJoints) {
    Json j;
    j["index"] = e.index;
    j["t"] = num(startS_ + e.simTimeS);
    j["run_time_s"] = num(e.simTimeS);
    j["phase"] = e.phase;
    j["action"] = e.action;
    j["steps"] = steps(e.steps);
    j["heuristic"] = toString(e.heuristic);
    j["heuristic_value"] = num(e.heuristicValue);
    if (e.haveMeasurement) {
        j["measured_tip_mm"] = vec(e.measuredTipMm);
        j["measured_direction"] = vec(e.measuredDirection);
    }
    j["alpha_commanded_deg"] = num(e.alphaCommandedDeg);
    j["beta_commanded_deg"] = num(e.betaCommandedDeg);
    j["depth_commanded_mm"] = num(e.depthCommandedMm);
    j["compute_time_ms"] = num(e.computeTimeMs);
    if (e.haveTruth) {
        Json t{{"angle_error_deg", num(e.trueAngleErrorDeg)},
               {"tip_to_entry_mm", num(e.trueTipToEntryMm)},
               {"tip_mm", vec(e.trueTipMm)},
               {"direction", vec(e.trueDirection)}};
        if (trueJoints) t["joints"] = joints(*trueJoints);
        j["truth"] = t;
    }
    j["finished"] = e.finished;
    j["status"] = toString(e.status);
    if (!e.message.empty()) j["message"] = e.message;
    write("step", j.dump());
}

void SessionRecorder::onOperator(OperatorAction a, const std::string& detail, double timeS) {
    Json j;
    j["t"] = num(timeS);
    j["action"] = toString(a);
    if (!detail.empty()) j["detail"] = detail;
    write("operator", j.dump());
}

void SessionRecorder::onEvent(const std::string& type, const std::string& fieldsJson, double timeS) {
    Json fields = Json::parse(fieldsJson, nullptr, false);
    if (fields.is_discarded() || !fields.is_object())
        throw Failure(ErrorKind::BadInput, "session event '" + type + "': fields are not one JSON object");
    Json j;
    j["t"] = num(timeS);
    for (auto it = fields.begin(); it != fields.end(); ++it)
        if (it.key() != "type" && it.key() != "seq" && it.key() != "t") j[it.key()] = it.value();
    write(type, j.dump());
}

void SessionRecorder::onResult(const RunResult& r) {
    Json j = Json::parse(runResultJson(r));
    j["heuristic"] = toString(r.heuristic);
    if (!r.message.empty()) j["message"] = r.message;
    j["truth"] = r.haveTruth;
    j["steps"]["coarse_rotation"] = r.steps.coarseRotation;
    j["steps"]["readings"] = r.steps.readings;
    j["steps"]["samples"] = r.steps.samples;
    write("result", j.dump());
}

// ---- the reader -------------------------------------------------------------------------

namespace {

void parseEvent(SessionLog& log, const Json& j, int seq, const std::string& where) {
    const std::string type = rstr(j, "type", where, true);
    using K = SessionLog::Kind;
    auto single = [&](K k) { log.order.push_back({k, 0}); };
    if (type == "session") {
        bad(where, "a second session header");
    } else if (type == "scenario") {
        log.scenarioName = rstr(j, "name", where);
        const auto it = j.find("scenario");
        if (it != j.end() && it->is_object()) {
            try {
                log.scenario = parseScenario(it->dump(), where + ": scenario");
            } catch (const std::exception& e) {
                bad(where, e.what());
            }
            if (log.scenarioName.empty()) log.scenarioName = log.scenario->name;
        }
        single(K::Scenario);
    } else if (type == "devices") {
        SessionDevices d;
        d.trackerUrl = rstr(j, "tracker_url", where);
        d.robotUrl = rstr(j, "robot_url", where);
        d.description = rstr(j, "description", where);
        d.truth = rbool(j, "truth", where);
        d.clock = rbool(j, "clock", where);
        if (j.contains("simulator")) {
            const Json& s = robj(j, "simulator", where);
            SimulatorInfo info;
            info.scenario = rstr(s, "scenario", where);
            info.scenarioHash = rstr(s, "scenario_hash", where);
            if (s.contains("seed") && s["seed"].is_number_unsigned()) info.seed = s["seed"].get<unsigned long long>();
            d.simulator = info;
        }
        log.devices = d;
        single(K::Devices);
    } else if (type == "plan") {
        Plan p;
        p.entryMm = rvec(j, "entry_mm", where);
        p.targetMm = rvec(j, "target_mm", where);
        log.plan = p;
        if (j.contains("registration")) {
            const Json& r = robj(j, "registration", where);
            SessionRegistration reg;
            reg.imageToTracker = rpose12(r, "image_to_tracker", where);
            reg.freMm = rnum(r, "fre_mm", where);
            reg.fiducials = rint(r, "fiducials", where);
            reg.expectedTreMm = ropt(r, "expected_tre_mm", where);
            reg.source = rstr(r, "source", where);
            log.registration = reg;
        }
        single(K::Plan);
    } else if (type == "parameters") {
        RunParameters p;
        const std::string w = rstr(j, "workflow", where, true), s = rstr(j, "strategy", where, true),
                          h = rstr(j, "heuristic", where, true);
        const auto wk = workflowFromString(w);
        const auto sk = strategyFromString(s);
        const auto hk = heuristicFromString(h);
        if (!wk) bad(where, "unknown workflow '" + w + "'");
        if (!sk) bad(where, "unknown strategy '" + s + "'");
        if (!hk) bad(where, "unknown heuristic '" + h + "'");
        p.workflow = *wk;
        p.strategy = *sk;
        p.heuristic = *hk;
        p.insert = rbool(j, "insert", where, true);
        if (j.contains("values")) {
            const Json& values = robj(j, "values", where);
            for (auto it = values.begin(); it != values.end(); ++it) {
                if (!it->is_number()) bad(where, "parameter '" + it.key() + "' is not a number");
                const Status s = setParameter(p, it.key(), it->get<double>());
                if (!s) log.unknownParameters.push_back(it.key() + " (" + s.message() + ")");
            }
        }
        log.params = p;
        RunParameters asked = p;
        if (j.contains("requested")) {
            const Json& values = robj(j, "requested", where);
            for (auto it = values.begin(); it != values.end(); ++it) {
                if (!it->is_number())
                    bad(where, "requested parameter '" + it.key() + "' is not a number");
                const Status s = setParameter(asked, it.key(), it->get<double>());
                if (!s) log.unknownParameters.push_back(it.key() + " (" + s.message() + ")");
            }
        }
        log.requestedParams = asked;
        single(K::Parameters);
    } else if (type == "calibration") {
        LoggedCalibration c;
        c.source = rstr(j, "source", where);
        c.ok = rstr(j, "status", where, true) == "ok";
        c.reason = rstr(j, "reason", where);
        if (c.ok) {
            const Json& tool = robj(j, "tool", where);
            c.tool.tipInSensorMm = rvec(tool, "tip_in_sensor_mm", where);
            c.tool.baseInSensorMm = rvec(tool, "base_in_sensor_mm", where);
            c.stage.matrix = rmatrix(robj(j, "stage", where), "matrix", where);
        }
        c.createdUtc = rstr(j, "created_utc", where);
        c.method = rstr(j, "method", where);
        c.devices = rstr(j, "devices", where);
        c.pivotRmsErrorMm = ropt(j, "pivot_rms_error_mm", where);
        c.spinErrorDeg = ropt(j, "spin_error_deg", where);
        c.stageResidualRmsMm = ropt(j, "stage_residual_rms_mm", where);
        c.simTimeS = j.contains("sim_time_s") ? rnum(j, "sim_time_s", where) : 0.0;
        log.calibration = c;
        single(K::Calibration);
    } else if (type == "start") {
        SessionStart s;
        s.timeS = rnum(j, "t", where);
        if (j.contains("truth")) {
            const Json& t = robj(j, "truth", where);
            s.haveTruth = true;
            s.initialAngleErrorDeg = rnum(t, "initial_angle_error_deg", where);
            s.initialTargetDisplacementMm = rnum(t, "initial_target_displacement_mm", where);
            s.tipMm = rvec(t, "tip_mm", where);
            s.direction = rvec(t, "direction", where);
            s.joints = rjoints(robj(t, "joints", where), where);
        }
        log.start = s;
        single(K::Start);
    } else if (type == "sample") {
        LoggedSample s;
        s.event = seq;
        s.sample.acquiredAtS = rnum(j, "t", where);
        s.sample.status = rtoolStatus(rstr(j, "status", where, true), where);
        s.use = ruse(rstr(j, "use", where, true), where);
        if (j.contains("pose")) s.sample.sensorToTracker = rpose7(j, "pose", where);
        log.order.push_back({K::Sample, static_cast<int>(log.samples.size())});
        log.samples.push_back(s);
    } else if (type == "reading") {
        LoggedReading r;
        r.event = seq;
        r.timeS = rnum(j, "t", where);
        r.reading.ok = rbool(j, "ok", where);
        if (r.reading.ok) {
            r.reading.sensorToTracker = rpose12(j, "pose", where);
            r.reading.samplesUsed = rint(j, "samples_used", where);
            r.reading.positionStdErrMm = rnum(j, "position_std_err_mm", where);
            r.reading.rotationStdErrDeg = rnum(j, "rotation_std_err_deg", where);
        }
        log.order.push_back({K::Reading, static_cast<int>(log.readings.size())});
        log.readings.push_back(r);
    } else if (type == "motion") {
        LoggedMotion m;
        m.event = seq;
        m.motion.sentAtS = rnum(j, "t", where);
        m.motion.command = rrequest(robj(j, "command", where), where);
        m.motion.result.outcome = routcome(rstr(j, "outcome", where, true), where);
        m.motion.result.reason = rstr(j, "reason", where);
        m.motion.result.completedAtS = rnum(j, "completed_at_s", where);
        m.motion.result.started = rbool(j, "started", where, true);
        log.order.push_back({K::Motion, static_cast<int>(log.motions.size())});
        log.motions.push_back(m);
    } else if (type == "decision") {
        LoggedDecision d;
        d.event = seq;
        d.number = rint(j, "n", where, -1);
        if (d.number != static_cast<int>(log.decisions.size()))
            bad(where, "decision " + std::to_string(d.number) + " where " + std::to_string(log.decisions.size()) +
                           " was expected");
        d.timeS = rnum(j, "t", where);
        d.phase = rstr(j, "phase", where);
        d.request = rrequest(robj(j, "request", where), where);
        d.heuristicValue = rnum(j, "heuristic_value", where, false);
        d.computeMs = j.contains("compute_ms") ? rnum(j, "compute_ms", where) : 0.0;
        log.order.push_back({K::Decision, static_cast<int>(log.decisions.size())});
        log.decisions.push_back(d);
    } else if (type == "step") {
        LoggedStep s;
        s.event = seq;
        StepEvent& e = s.step;
        e.index = rint(j, "index", where);
        e.simTimeS = rnum(j, "run_time_s", where);
        e.phase = rstr(j, "phase", where);
        e.action = rstr(j, "action", where);
        e.steps = rsteps(robj(j, "steps", where), where);
        if (const auto h = heuristicFromString(rstr(j, "heuristic", where))) e.heuristic = *h;
        e.heuristicValue = rnum(j, "heuristic_value", where, false);
        e.haveMeasurement = j.contains("measured_tip_mm");
        if (e.haveMeasurement) {
            e.measuredTipMm = rvec(j, "measured_tip_mm", where);
            e.measuredDirection = rvec(j, "measured_direction", where);
        }
        e.alphaCommandedDeg = rnum(j, "alpha_commanded_deg", where);
        e.betaCommandedDeg = rnum(j, "beta_commanded_deg", where);
        e.depthCommandedMm = rnum(j, "depth_commanded_mm", where);
        e.computeTimeMs = rnum(j, "compute_time_ms", where, false);
        if (j.contains("truth")) {
            const Json& t = robj(j, "truth", where);
            e.haveTruth = true;
            e.trueAngleErrorDeg = rnum(t, "angle_error_deg", where);
            e.trueTipToEntryMm = rnum(t, "tip_to_entry_mm", where);
            e.trueTipMm = rvec(t, "tip_mm", where);
            e.trueDirection = rvec(t, "direction", where);
            if (t.contains("joints")) {
                s.haveJoints = true;
                s.trueJoints = rjoints(robj(t, "joints", where), where);
            }
        }
        e.finished = rbool(j, "finished", where);
        e.status = rstatus(j, "status", where);
        e.message = rstr(j, "message", where);
        log.order.push_back({K::Step, static_cast<int>(log.steps.size())});
        log.steps.push_back(s);
    } else if (type == "operator") {
        LoggedOperator o;
        o.event = seq;
        o.timeS = rnum(j, "t", where, false);
        const std::string a = rstr(j, "action", where, true);
        const auto act = operatorActionFromString(a);
        if (!act) bad(where, "unknown operator action '" + a + "'");
        o.action = *act;
        o.detail = rstr(j, "detail", where);
        log.order.push_back({K::Operator, static_cast<int>(log.operators.size())});
        log.operators.push_back(o);
    } else if (type == "result") {
        RunResult r;
        r.scenario = rstr(j, "scenario", where);
        const auto wk = workflowFromString(rstr(j, "workflow", where, true));
        const auto sk = strategyFromString(rstr(j, "strategy", where, true));
        if (wk) r.workflow = *wk;
        if (sk) r.strategy = *sk;
        if (const auto h = heuristicFromString(rstr(j, "heuristic", where))) r.heuristic = *h;
        r.status = rstatus(j, "status", where);
        r.converged = rbool(j, "converged", where);
        r.message = rstr(j, "message", where);
        r.haveTruth = rbool(j, "truth", where);
        const Json& ini = robj(j, "initial", where);
        r.initialAngleErrorDeg = rnum(ini, "angle_error_deg", where);
        r.initialTargetDisplacementMm = rnum(ini, "target_displacement_mm", where);
        r.steps = rsteps(robj(j, "steps", where), where);
        const Json& fin = robj(j, "final", where);
        r.finalAngleErrorDeg = rnum(fin, "angle_error_deg", where);
        r.finalEntryErrorMm = rnum(fin, "entry_error_mm", where);
        r.finalTargetDisplacementMm = rnum(fin, "target_displacement_mm", where);
        r.simTimeS = rnum(j, "sim_time_s", where);
        r.computeTimeMs = rnum(j, "compute_time_ms", where);
        log.result = r;
        single(K::Result);
    } else {
        LoggedOther o;
        o.event = seq;
        o.type = type;
        o.json = j.dump();
        log.order.push_back({K::Other, static_cast<int>(log.others.size())});
        log.others.push_back(o);
    }
}

void parseHeader(SessionLog& log, const Json& j, const std::string& where) {
    if (!j.is_object() || j.value("type", std::string()) != "session" || j.value("schema", std::string()) != kSessionLogSchema)
        bad(where, std::string("not a session log (the first line is not a \"") + kSessionLogSchema + "\" header)");
    const std::string v = rstr(j, "version", where, true);
    int major = 0, minor = 0;
    char dot = 0;
    std::istringstream in(v);
    if (!(in >> major >> dot >> minor) || dot != '.' || !in.eof() || major < 1 || minor < 0)
        bad(where, "version '" + v + "' is not MAJOR.MINOR");
    if (major > kSessionLogMajor)
        bad(where, "session log version " + v + " is newer than this vrcm reads (" + std::to_string(kSessionLogMajor) +
                       ".x): use a newer vrcm");
    log.major = major;
    log.minor = minor;
    log.createdUtc = rstr(j, "created_utc", where);
    log.program = rstr(j, "program", where);
    log.version = rstr(j, "program_version", where);
    log.order.push_back({SessionLog::Kind::Header, 0});
}

}  // namespace

Result<SessionLog> parseSessionLog(const std::string& text, const std::string& origin) {
    SessionLog log;
    log.path = origin;
    std::vector<std::string> lines;
    std::size_t pos = 0;
    while (pos < text.size()) {
        std::size_t nl = text.find('\n', pos);
        if (nl == std::string::npos) nl = text.size();
        lines.push_back(text.substr(pos, nl - pos));
        pos = nl + 1;
    }
    // Trailing empty lines (and the NUL padding a power loss may leave) are not events.
    while (!lines.empty() && lines.back().find_first_not_of(std::string("\r\t \0", 4)) == std::string::npos)
        lines.pop_back();
    if (lines.empty()) return Error{ErrorKind::BadInput, origin + ": empty, not a session log"};
    try {
        for (std::size_t i = 0; i < lines.size(); ++i) {
            const std::string where = origin + ":" + std::to_string(i + 1);
            const bool last = i + 1 == lines.size();
            Json j = Json::parse(lines[i], nullptr, false);
            if (j.is_discarded() || !j.is_object()) {
                if (i == 0) bad(where, "not a session log (the first line is not a JSON object)");
                if (last) {
                    log.truncated = true;
                    log.truncation = "line " + std::to_string(i + 1) + " is cut short (" +
                                     std::to_string(lines[i].size()) + " bytes): dropped";
                    log.lines = static_cast<int>(lines.size());
                    break;
                }
                bad(where, "not a JSON object");
            }
            if (i == 0) {
                parseHeader(log, j, where);
                log.lines = 1;
                continue;
            }
            const auto seq = j.find("seq");
            if (seq == j.end() || !seq->is_number_integer() || seq->get<long long>() != static_cast<long long>(i))
                bad(where, "'seq' is not " + std::to_string(i) + " (a line is missing or out of order)");
            parseEvent(log, j, static_cast<int>(i), where);
            log.lines = static_cast<int>(i + 1);
        }
    } catch (const Failure& f) {
        return f.error();
    }
    // Every run writes its result event last, however it ends (a fault too): a log without
    // one stops early even when its last line is whole (a crash between two lines).
    if (!log.truncated && !log.result) {
        log.truncated = true;
        log.truncation = "no result event after line " + std::to_string(log.lines) + " (every line it holds is whole)";
    }
    return log;
}

Result<SessionLog> readSessionLog(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return Error{ErrorKind::Io, "cannot read session log '" + path + "'"};
    std::ostringstream ss;
    ss << f.rdbuf();
    std::string bytes = ss.str();
    bool cut = false;
    if (bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f && static_cast<unsigned char>(bytes[1]) == 0x8b) {
        try {
            bytes = inflateTolerant(bytes, cut);
        } catch (const Failure& e) {
            return Error{ErrorKind::Io, path + ": " + e.error().message};
        }
    }
    Result<SessionLog> log = parseSessionLog(bytes, path);
    if (log && cut && !log->truncated) {
        // The compressed stream ends early but every line it holds is whole.
        log->truncated = true;
        log->truncation = "the compressed stream ends early (every line it holds is whole)";
    }
    return log;
}

}  // namespace vrcm
