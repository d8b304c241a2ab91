#include "devices/files/ItkTransformFile.h"

#include <cctype>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "control/core/Text.h"
#include "devices/files/AtomicFile.h"

namespace vrcm {

namespace {

struct Entry {
    std::string className;  // without the _double_3_3 suffix
    int line = 0;
    std::vector<double> parameters, fixed;
    bool hasParameters = false, hasFixed = false;
};

std::string trim(const std::string& s) {
    const std::size_t b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return {};
    const std::size_t e = s.find_last_not_of(" \t\r\n");
    return s.substr(b, e - b + 1);
}

// ITK's elementary rotations (Euler3DTransform::ComputeMatrix).
Matrix3d aboutX(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); }
Matrix3d aboutY(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix(); }
Matrix3d aboutZ(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); }

Result<Eigen::Matrix4d> toMatrix(const Entry& e, const std::string& origin) {
    const std::string where = origin + ": line " + std::to_string(e.line) + ": " + e.className + ": ";
    auto need = [&](std::size_t np, std::size_t minFixed, std::size_t maxFixed) -> Status {
        if (e.parameters.size() != np)
            return Status::badInput(where + format("%zu parameters, %zu expected", e.parameters.size(), np));
        if (e.fixed.size() < minFixed || e.fixed.size() > maxFixed)
            return Status::badInput(where + format("%zu fixed parameters, %zu expected", e.fixed.size(), maxFixed));
        return Status::success();
    };
    Matrix3d A = Matrix3d::Identity();
    Vector3d t = Vector3d::Zero(), c = Vector3d::Zero();
    const std::string& n = e.className;
    if (n == "AffineTransform" || n == "MatrixOffsetTransformBase" || n == "Rigid3DTransform") {
        if (const Status s = need(12, 0, 3); !s) return s;
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k) A(r, k) = e.parameters[static_cast<std::size_t>(3 * r + k)];
        t = Vector3d(e.parameters[9], e.parameters[10], e.parameters[11]);
    } else if (n == "Euler3DTransform") {
        if (const Status s = need(6, 0, 4); !s) return s;
        const double ax = e.parameters[0], ay = e.parameters[1], az = e.parameters[2];
        const bool zyx = e.fixed.size() == 4 && e.fixed[3] != 0.0;
        A = zyx ? Matrix3d(aboutZ(az) * aboutY(ay) * aboutX(ax)) : Matrix3d(aboutZ(az) * aboutX(ax) * aboutY(ay));
        t = Vector3d(e.parameters[3], e.parameters[4], e.parameters[5]);
    } else if (n == "VersorRigid3DTransform" || n == "Similarity3DTransform") {
        const bool similarity = n == "Similarity3DTransform";
        if (const Status s = need(similarity ? 7 : 6, 0, 3); !s) return s;
        const Vector3d v(e.parameters[0], e.parameters[1], e.parameters[2]);
        if (v.squaredNorm() > 1.0 + 1e-12)
            return Error{ErrorKind::BadInput, where + "the versor's vector part is longer than 1"};
        const double w = std::sqrt(std::max(0.0, 1.0 - v.squaredNorm()));
        A = Eigen::Quaterniond(w, v.x(), v.y(), v.z()).toRotationMatrix();
        t = Vector3d(e.parameters[3], e.parameters[4], e.parameters[5]);
        if (similarity) A *= e.parameters[6];
    } else if (n == "TranslationTransform") {
        if (const Status s = need(3, 0, 0); !s) return s;
        t = Vector3d(e.parameters[0], e.parameters[1], e.parameters[2]);
    } else if (n == "IdentityTransform") {
        if (const Status s = need(0, 0, 0); !s) return s;
    } else {
        return Error{ErrorKind::BadInput,
                     where + "not a linear transform vrcm reads (AffineTransform, MatrixOffsetTransformBase, "
                             "Rigid3DTransform, Euler3DTransform, VersorRigid3DTransform, Similarity3DTransform, "
                             "TranslationTransform, IdentityTransform)"};
    }
    if (e.fixed.size() >= 3) c = Vector3d(e.fixed[0], e.fixed[1], e.fixed[2]);
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = A;
    m.topRightCorner<3, 1>() = t + c - A * c;
    if (!m.allFinite()) return Error{ErrorKind::BadInput, where + "not finite"};
    return m;
}

Result<std::string> slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return Error{ErrorKind::Io, "cannot read '" + path + "'"};
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

std::string number(double v) { return shortest(v == 0.0 ? 0.0 : v); }

bool allOf(const std::string& s, int (*pred)(int)) {
    if (s.empty()) return false;
    for (const char c : s)
        if (!pred(static_cast<unsigned char>(c))) return false;
    return true;
}

// ITK's transform type: <Class>_<double|float>_<dim>_<dim>, the class alphanumeric. (Split by
// hand: std::regex draws GCC -Wmaybe-uninitialized warnings from its own headers.)
struct TransformType {
    std::string className, inputDim, outputDim;
};
std::optional<TransformType> parseTransformType(const std::string& value) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    for (std::size_t us; (us = value.find('_', start)) != std::string::npos; start = us + 1)
        parts.push_back(value.substr(start, us - start));
    parts.push_back(value.substr(start));
    if (parts.size() != 4 || !allOf(parts[0], ::isalnum) ||
        (parts[1] != "double" && parts[1] != "float") || !allOf(parts[2], ::isdigit) ||
        !allOf(parts[3], ::isdigit))
        return std::nullopt;
    return TransformType{parts[0], parts[2], parts[3]};
}

}  // namespace

Eigen::Matrix4d flipLpsRas(const Eigen::Matrix4d& m) {
    Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
    f(0, 0) = f(1, 1) = -1.0;
    return f * m * f;
}

Result<Eigen::Matrix4d> parseItkTransformText(const std::string& text, const std::string& origin) {
    std::vector<Entry> entries;
    std::istringstream in(text);
    std::string raw;
    int lineNo = 0;
    while (std::getline(in, raw)) {
        ++lineNo;
        const std::string line = trim(raw);
        if (line.empty() || line[0] == '#') continue;
        const std::size_t colon = line.find(':');
        if (colon == std::string::npos)
            return Error{ErrorKind::BadInput, origin + ": line " + std::to_string(lineNo) + ": expected 'Name: value'"};
        const std::string key = trim(line.substr(0, colon)), value = trim(line.substr(colon + 1));
        if (key == "Transform") {
            const std::optional<TransformType> type = parseTransformType(value);
            if (!type)
                return Error{ErrorKind::BadInput, origin + ": line " + std::to_string(lineNo) + ": transform type '" +
                                                      value + "' is not <Class>_<double|float>_<dim>_<dim>"};
            if (type->inputDim != "3" || type->outputDim != "3")
                return Error{ErrorKind::BadInput, origin + ": line " + std::to_string(lineNo) + ": " + value +
                                                      " is not a 3-D transform"};
            Entry e;
            e.className = type->className;
            e.line = lineNo;
            entries.push_back(e);
        } else if (key == "Parameters" || key == "FixedParameters") {
            if (entries.empty())
                return Error{ErrorKind::BadInput,
                             origin + ": line " + std::to_string(lineNo) + ": " + key + " before any Transform"};
            std::vector<double> values;
            if (!value.empty() && !parseNumbers(value, values))
                return Error{ErrorKind::BadInput, origin + ": line " + std::to_string(lineNo) + ": " + key +
                                                      " are not numbers"};
            Entry& e = entries.back();
            bool& seen = key == "Parameters" ? e.hasParameters : e.hasFixed;
            if (seen)
                return Error{ErrorKind::BadInput, origin + ": line " + std::to_string(lineNo) + ": " + key + " twice"};
            seen = true;
            (key == "Parameters" ? e.parameters : e.fixed) = values;
        } else {
            return Error{ErrorKind::BadInput,
                         origin + ": line " + std::to_string(lineNo) + ": unknown entry '" + key + "'"};
        }
    }
    if (entries.empty()) return Error{ErrorKind::BadInput, origin + ": no transform in the file"};
    std::size_t first = 0;
    if (entries[0].className == "CompositeTransform") {
        if (entries.size() != 2)
            return Error{ErrorKind::BadInput,
                         origin + format(": a composite of %zu transforms; vrcm reads one linear transform",
                                         entries.size() - 1)};
        first = 1;
    } else if (entries.size() > 1) {
        return Error{ErrorKind::BadInput,
                     origin + format(": %zu transforms in one file; one is expected (Slicer refuses a list too)",
                                     entries.size())};
    }
    return toMatrix(entries[first], origin);
}

std::string itkTransformText(const Eigen::Matrix4d& m, const std::vector<std::string>& comments) {
    std::string s = "#Insight Transform File V1.0\n";
    for (const std::string& c : comments) s += "# " + oneLine(c) + "\n";
    s += "#Transform 0\nTransform: AffineTransform_double_3_3\nParameters:";
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) s += " " + number(m(r, k));
    for (int r = 0; r < 3; ++r) s += " " + number(m(r, 3));
    s += "\nFixedParameters: 0 0 0\n";
    return s;
}

Result<Eigen::Matrix4d> readSlicerTransformFile(const std::string& path) {
    const Result<std::string> text = slurp(path);
    if (!text) return text.error();
    const Result<Eigen::Matrix4d> fromParentLps = parseItkTransformText(*text, path);
    if (!fromParentLps) return fromParentLps.error();
    const Eigen::Matrix4d fromParentRas = flipLpsRas(*fromParentLps);
    if (std::abs(fromParentRas.topLeftCorner<3, 3>().determinant()) < 1e-12)
        return Error{ErrorKind::BadInput, path + ": the transform is singular"};
    return Eigen::Matrix4d(fromParentRas.inverse());
}

Status writeSlicerTransformFile(const std::string& path, const Eigen::Matrix4d& toParentRas,
                                const std::vector<std::string>& comments) {
    if (!toParentRas.allFinite() || std::abs(toParentRas.topLeftCorner<3, 3>().determinant()) < 1e-12)
        return Status::badInput(path + ": the transform is singular or not finite");
    return writeFileAtomically(path, itkTransformText(flipLpsRas(toParentRas.inverse()), comments));
}

Result<Pose> readRigidTransformFile(const std::string& path, double tolerance) {
    const Result<Eigen::Matrix4d> m = readSlicerTransformFile(path);
    if (!m) return m.error();
    const Matrix3d R = m->topLeftCorner<3, 3>();
    const double err = (R.transpose() * R - Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (err > tolerance || R.determinant() < 0)
        return Error{ErrorKind::BadInput,
                     path + format(": not a rigid transform (scale, shear or reflection: |R^T R - I| = %.2g)", err)};
    // Re-orthonormalise so the Pose is exactly rigid.
    const Eigen::JacobiSVD<Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
    return makePose(svd.matrixU() * svd.matrixV().transpose(), m->topRightCorner<3, 1>());
}

Status writeRigidTransformFile(const std::string& path, const Pose& toParentRas, const std::vector<std::string>& comments) {
    return writeSlicerTransformFile(path, toParentRas.matrix(), comments);
}

}  // namespace vrcm
