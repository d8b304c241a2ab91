#pragma once
// PLUS sequence metafiles (.igs.mha, .seq.mha, .mha) holding tracking data only, as PLUS
// (vtkPlusMetaImageSequenceIO) and 3D Slicer's Sequences module (its linear-transform sequence
// storage node) write and read them: a MetaIO image header with no pixels (DimSize = 0 0 N,
// Kinds = domain domain list, ElementDataFile = LOCAL last) whose per-frame fields are
//     Seq_Frame0000_NeedleToTrackerTransform = 16 numbers, the 4x4 matrix row by row (mm)
//     Seq_Frame0000_NeedleToTrackerTransformStatus = OK | MISSING | OUT_OF_VIEW | OUT_OF_VOLUME | INVALID
//     Seq_Frame0000_Timestamp = seconds
// Frame numbers have at least four digits (Seq_Frame0000 ... Seq_Frame9999, Seq_Frame10000).
// A transform is named for what it maps (NeedleTipToTracker maps needle-tip coordinates to the
// tracker's), as PLUS names them; Slicer makes one sequence per transform name, indexed by time.
#include <string>
#include <utility>
#include <vector>

#include "control/core/Error.h"
#include "control/geometry/Geometry.h"

namespace vrcm {

struct SequenceTransform {
    std::string name;             // "NeedleToTracker" (written as NeedleToTrackerTransform)
    Pose pose = Pose::Identity();
    std::string status = "OK";    // PLUS's TransformStatus words
};

struct SequenceFrame {
    double timestampS = 0.0;
    std::vector<SequenceTransform> transforms;
    std::vector<std::pair<std::string, std::string>> fields;  // further per-frame fields
};

struct SequenceFile {
    // Header fields beyond the MetaIO ones the writer sets (e.g. a constant calibration
    // transform); written before the frames, in this order.
    std::vector<std::pair<std::string, std::string>> fields;
    std::vector<SequenceFrame> frames;
};

std::string sequenceMetafileText(const SequenceFile& file);
// BadInput naming the line for a malformed header (a field without '=', a transform that is
// not 16 numbers, a frame number that is not one); the MetaIO fields are read, not checked
// beyond NDims, DimSize and ElementDataFile.
Result<SequenceFile> parseSequenceMetafile(const std::string& text, const std::string& origin);
// Written whole or not at all (devices/files/AtomicFile.h).
Status saveSequenceMetafile(const std::string& path, const SequenceFile& file);
Result<SequenceFile> loadSequenceMetafile(const std::string& path);

// The 16 numbers of a pose's 4x4 matrix, row by row, and back.
std::string matrixText(const Pose& p);
bool parseMatrixText(const std::string& text, Pose& out);

}  // namespace vrcm
