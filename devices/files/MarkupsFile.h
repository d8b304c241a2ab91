#pragma once
// 3D Slicer Markups JSON files (.mrk.json), read and written as Slicer 5 does (schema
// markups-schema-v1.0.3, the "@schema" URL Slicer itself writes; any 1.x.y is read, as Slicer
// reads them). vrcm uses two kinds:
//   - fiducial lists: a "Fiducial" markup (Slicer's point list), one control point per fiducial,
//     labelled ("F-1", ...); image fiducials in image RAS, tracker fiducials in tracker
//     coordinates (which Slicer shows as its RAS world, as OpenIGTLink transforms are);
//   - image plans: a "Line" markup whose two control points are the entry and the target
//     (labels "entry" and "target"), or a point list with points labelled so.
//
// Coordinates. Slicer keeps points in RAS and writes them in the markup's "coordinateSystem",
// "LPS" (its default since Slicer 4.11) or "RAS", negating x and y for LPS (and the first two
// rows of each control point's orientation). Here too: MarkupsPoint::ras is always RAS;
// Markups::coordinates says what the file used (read) or is to use (write).
//
// Reading follows the schema's rules: "@schema" and "markups" required; each markup's "type"
// one of the schema's types; known fields of the right JSON type; "position" 3 finite numbers,
// or absent or "" (Slicer's form for a point whose positionStatus is "undefined");
// "coordinateUnits" "mm" (or the coded form ["mm", "UCUM", ...]). Unknown fields are allowed, as
// the schema allows them. Any problem is one BadInput message naming the file and the field.
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "control/geometry/Geometry.h"
#include "control/workflow/RunTypes.h"

namespace vrcm {

enum class MarkupsCoordinates { LPS, RAS };

struct MarkupsPoint {
    std::string id;
    std::string label;
    std::string description;
    Vector3d ras = Vector3d::Zero();
    bool defined = true;   // positionStatus "defined"; false for "undefined" or "preview"
    bool selected = true;
    bool locked = false;
    bool visible = true;
};

struct Markups {
    std::string type = "Fiducial";  // "Fiducial", "Line", "Angle", "Curve", "ClosedCurve", "Plane", "ROI"
    std::string name;               // Slicer names the node after the file when this is empty
    MarkupsCoordinates coordinates = MarkupsCoordinates::LPS;
    bool locked = false;
    std::vector<MarkupsPoint> points;

    // The defined points, in order.
    std::vector<MarkupsPoint> definedPoints() const;
};

// The "@schema" value written.
extern const char* const kMarkupsSchemaUrl;

Result<std::vector<Markups>> parseMarkupsJson(const std::string& text, const std::string& origin = "markups");
Result<std::vector<Markups>> readMarkupsFile(const std::string& path);
// One markup per file, as Slicer writes it (Slicer 5 loads every markup of a file but keeps the
// file name only when there is one, so that saving does not overwrite it; older versions read the
// first only).
std::string markupsToJson(const Markups& markups);
Status writeMarkupsFile(const std::string& path, const Markups& markups);

// A fiducial list: the file's first markup of type "Fiducial" (its defined points).
Result<Markups> readFiducialList(const std::string& path);

// Fiducials of two lists paired for a registration (defined points only):
//   by label, when every label on both sides is present and unique and at least 3 are common
//   (labels on one side only are left out, with a note);
//   by order, when the labels do not pair them (none in common, missing or repeated) and the
//   counts are equal (as SlicerIGT's Fiducial Registration Wizard pairs them).
// Otherwise refused, saying why.
struct FiducialPairs {
    std::string method;                 // "label" or "order"
    std::vector<std::string> labels;    // the image point's label (or "#n" when it has none)
    std::vector<Vector3d> imageRas, tracker;
    std::vector<std::string> notes;     // points left out, pairing by order
};
Result<FiducialPairs> pairFiducialLists(const Markups& image, const Markups& tracker);

// An image plan: entry and target in image RAS, mm.
struct ImagePlan {
    Vector3d entryRas = Vector3d::Zero();
    Vector3d targetRas = Vector3d::Zero();
};

// From a file's markups: the first "Line" with two defined points (first the entry, unless
// the labels say otherwise), else the points labelled "entry" and "target" (any case) of a
// point list. Refused when neither is found or entry equals target.
Result<ImagePlan> imagePlanFromMarkups(const std::vector<Markups>& markups, const std::string& origin);
Result<ImagePlan> readImagePlan(const std::string& path);
// The plan in the tracker frame, as the station and the controller take it.
Plan trackerPlan(const ImagePlan& plan, const Pose& imageToTracker);
Markups markupsFromImagePlan(const ImagePlan& plan, const std::string& name = "Plan",
                             MarkupsCoordinates coordinates = MarkupsCoordinates::LPS);

}  // namespace vrcm
