// Slicer Markups JSON: what vrcm writes obeys the schema's rules (markups-schema-v1.0.3) and
// reads back, LPS and RAS; files in Slicer's own form (as Slicer 5 writes them, LPS, with
// undefined points and display properties, and the minimal hand-written form of Slicer's
// documentation) read with the coordinates converted; the plan and the fiducial pairing.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <set>

#include <nlohmann/json.hpp>

#include "devices/files/MarkupsFile.h"

using namespace vrcm;
using Json = nlohmann::json;

namespace {

std::string dataFile(const char* name) {
    return (std::filesystem::path(VRCM_TEST_DIR) / "devices" / "files" / "data" / name).string();
}

std::string tempPath(const std::string& name) {
    return (std::filesystem::temp_directory_path() / ("vrcm-markups-" + std::to_string(::getpid()) + "-" + name))
        .string();
}

Markups sample(MarkupsCoordinates cs) {
    Markups m;
    m.type = "Fiducial";
    m.name = "F";
    m.coordinates = cs;
    const Vector3d p[] = {{-60.5, 42.25, -170}, {55, 42.25, -165.125}, {1e-3, -7, 3e4}};
    for (int i = 0; i < 3; ++i) {
        MarkupsPoint q;
        q.label = "F-" + std::to_string(i + 1);
        q.ras = p[i];
        m.points.push_back(q);
    }
    m.points[1].description = "touched twice";
    return m;
}

// The schema's rules for what vrcm writes (types, enums, sizes, required members).
void expectSchemaValid(const Json& doc) {
    ASSERT_TRUE(doc.is_object());
    ASSERT_TRUE(doc.contains("@schema"));
    EXPECT_EQ(doc["@schema"], kMarkupsSchemaUrl);
    ASSERT_TRUE(doc["markups"].is_array());
    const std::set<std::string> types = {"Fiducial", "Line", "Angle", "Curve", "ClosedCurve", "Plane", "ROI"};
    for (const Json& m : doc["markups"]) {
        ASSERT_TRUE(m.is_object());
        ASSERT_TRUE(m.contains("type"));
        EXPECT_TRUE(types.count(m["type"].get<std::string>()));
        EXPECT_TRUE(m["coordinateSystem"] == "LPS" || m["coordinateSystem"] == "RAS");
        EXPECT_EQ(m["coordinateUnits"], "mm");
        EXPECT_TRUE(m["locked"].is_boolean());
        EXPECT_TRUE(m["fixedNumberOfControlPoints"].is_boolean());
        EXPECT_TRUE(m["labelFormat"].is_string());
        EXPECT_TRUE(m["lastUsedControlPointNumber"].is_number_integer());
        if (m.contains("name")) {
            EXPECT_TRUE(m["name"].is_string());
        }
        ASSERT_TRUE(m["controlPoints"].is_array());
        for (const Json& c : m["controlPoints"]) {
            for (const char* k : {"id", "label", "description", "associatedNodeID"}) EXPECT_TRUE(c[k].is_string()) << k;
            const std::string status = c["positionStatus"];
            EXPECT_TRUE(status == "defined" || status == "undefined" || status == "preview");
            if (status == "defined") {
                ASSERT_TRUE(c["position"].is_array());
                ASSERT_EQ(c["position"].size(), 3u);
                for (const Json& x : c["position"]) EXPECT_TRUE(x.is_number());
            }
            ASSERT_EQ(c["orientation"].size(), 9u);
            for (const Json& x : c["orientation"]) EXPECT_TRUE(x.is_number());
            for (const char* k : {"selected", "locked", "visibility"}) EXPECT_TRUE(c[k].is_boolean()) << k;
        }
        EXPECT_TRUE(m["measurements"].is_array());
    }
}

}  // namespace

TEST(MarkupsFile, WritesTheSchemaAndReadsBackInBothCoordinateSystems) {
    for (MarkupsCoordinates cs : {MarkupsCoordinates::LPS, MarkupsCoordinates::RAS}) {
        const Markups m = sample(cs);
        const std::string text = markupsToJson(m);
        const Json doc = Json::parse(text);
        expectSchemaValid(doc);
        const Json& cp = doc["markups"][0]["controlPoints"][0];
        // LPS negates x and y in the file; RAS keeps them.
        const double sign = cs == MarkupsCoordinates::LPS ? -1.0 : 1.0;
        EXPECT_DOUBLE_EQ(cp["position"][0].get<double>(), sign * -60.5);
        EXPECT_DOUBLE_EQ(cp["position"][1].get<double>(), sign * 42.25);
        EXPECT_DOUBLE_EQ(cp["position"][2].get<double>(), -170.0);
        EXPECT_DOUBLE_EQ(cp["orientation"][0].get<double>(), sign);
        EXPECT_DOUBLE_EQ(cp["orientation"][8].get<double>(), 1.0);

        const std::string path = tempPath(cs == MarkupsCoordinates::LPS ? "lps.mrk.json" : "ras.mrk.json");
        ASSERT_TRUE(writeMarkupsFile(path, m).ok());
        const Result<std::vector<Markups>> back = readMarkupsFile(path);
        std::remove(path.c_str());
        ASSERT_TRUE(back.ok()) << back.message();
        ASSERT_EQ(back->size(), 1u);
        const Markups& r = back->front();
        EXPECT_EQ(r.type, "Fiducial");
        EXPECT_EQ(r.name, "F");
        EXPECT_EQ(r.coordinates, cs);
        ASSERT_EQ(r.points.size(), 3u);
        for (std::size_t i = 0; i < 3; ++i) {
            EXPECT_EQ(r.points[i].label, m.points[i].label);
            EXPECT_EQ(r.points[i].ras, m.points[i].ras);  // exact: shortest round-trip numbers
            EXPECT_TRUE(r.points[i].defined);
        }
        EXPECT_EQ(r.points[1].description, "touched twice");
    }
}

TEST(MarkupsFile, ReadsSlicersOwnLpsFileWithAnUndefinedPoint) {
    const Result<std::vector<Markups>> doc = readMarkupsFile(dataFile("slicer-fiducials-lps.mrk.json"));
    ASSERT_TRUE(doc.ok()) << doc.message();
    const Markups& m = doc->front();
    EXPECT_EQ(m.coordinates, MarkupsCoordinates::LPS);
    ASSERT_EQ(m.points.size(), 4u);
    EXPECT_EQ(m.points[0].ras, Vector3d(12.5, -40.25, -101.0));
    EXPECT_EQ(m.points[1].ras, Vector3d(-55.0, 3.5, -88.75));
    EXPECT_FALSE(m.points[1].selected);
    EXPECT_TRUE(m.points[1].locked);
    EXPECT_EQ(m.points[1].description, "lateral marker");
    EXPECT_FALSE(m.points[2].defined);  // position "" with positionStatus "undefined"
    EXPECT_FALSE(m.points[3].visible);
    EXPECT_EQ(m.definedPoints().size(), 3u);
    const Result<Markups> list = readFiducialList(dataFile("slicer-fiducials-lps.mrk.json"));
    ASSERT_TRUE(list.ok());
    EXPECT_EQ(list->points.size(), 3u);
    EXPECT_EQ(list->points[2].label, "F-4");
}

TEST(MarkupsFile, PlansFromALineOrLabelledPoints) {
    // A Slicer line in RAS: first point the entry.
    Result<ImagePlan> p = readImagePlan(dataFile("slicer-plan-line-ras.mrk.json"));
    ASSERT_TRUE(p.ok()) << p.message();
    EXPECT_EQ(p->entryRas, Vector3d(22.0, 42.5, -128.0));
    EXPECT_EQ(p->targetRas, Vector3d(22.0, -37.5, -128.0));
    // The minimal form of Slicer's documentation, LPS, an older schema version, labelled points
    // in any case and order: the same plan.
    p = readImagePlan(dataFile("slicer-entry-target-lps.mrk.json"));
    ASSERT_TRUE(p.ok()) << p.message();
    EXPECT_EQ(p->entryRas, Vector3d(22.0, 42.5, -128.0));
    EXPECT_EQ(p->targetRas, Vector3d(22.0, -37.5, -128.0));
    // What vrcm writes reads back, and a reversed line labelled target/entry is understood.
    Markups line = markupsFromImagePlan({Vector3d(1, 2, 3), Vector3d(4, 5, 6)});
    expectSchemaValid(Json::parse(markupsToJson(line)));
    Result<std::vector<Markups>> doc = parseMarkupsJson(markupsToJson(line));
    ASSERT_TRUE(doc.ok());
    p = imagePlanFromMarkups(*doc, "plan");
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(p->entryRas, Vector3d(1, 2, 3));
    std::swap(line.points[0], line.points[1]);
    doc = parseMarkupsJson(markupsToJson(line));
    p = imagePlanFromMarkups(*doc, "plan");
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(p->entryRas, Vector3d(1, 2, 3));
    EXPECT_EQ(p->targetRas, Vector3d(4, 5, 6));
    // No plan in a plain fiducial list.
    p = imagePlanFromMarkups(*parseMarkupsJson(markupsToJson(sample(MarkupsCoordinates::LPS))), "f.mrk.json");
    ASSERT_FALSE(p.ok());
    EXPECT_NE(p.message().find("no plan"), std::string::npos) << p.message();
}

TEST(MarkupsFile, AcceptsEverySlicerSchemaVersionUrl) {
    for (const char* schema :
         {"https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/"
          "Resources/Schema/markups-schema-v1.0.3.json#",
          "markups-schema-v1.12.0.json", "X/MARKUPS-SCHEMA-V1.0.0.JSON##",
          "a/markups-schema-v1.0.3.json/markups-schema-v1.2.3.json"}) {
        const std::string text = std::string(R"({"@schema": ")") + schema + R"(", "markups": []})";
        EXPECT_TRUE(parseMarkupsJson(text, "m.mrk.json").ok()) << schema;
    }
}

TEST(MarkupsFile, RefusesWhatTheSchemaRefusesNamingTheField) {
    const std::string head = R"({"@schema": "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/Resources/Schema/markups-schema-v1.0.3.json#", "markups": )";
    struct Case {
        std::string text, expect;
    } cases[] = {
        {"not json", "malformed JSON at line 1"},
        {std::string(80000, '[') + std::string(80000, ']'), "nested deeper than"},
        {R"({"@schema": "x/markups-schema-v1.0.3.json#", "@schema": "y", "markups": []})",
         "key given twice"},
        {R"({"markups": []})", "no \"@schema\""},
        {R"({"@schema": "https://example.org/other-schema.json", "markups": []})",
         "not a Slicer markups schema"},
        {R"({"@schema": "x/markups-schema-v2.0.3.json#", "markups": []})",
         "not a Slicer markups schema"},
        {R"({"@schema": "x/markups-schema-v1.0.json", "markups": []})",
         "not a Slicer markups schema"},
        {R"({"@schema": "x/markups-schema-v1.0.3.4.json", "markups": []})",
         "not a Slicer markups schema"},
        {R"({"@schema": "x/markups-schema-v1..3.json", "markups": []})",
         "not a Slicer markups schema"},
        {R"({"@schema": "x/markups-schema-v1.0.3.json#x", "markups": []})",
         "not a Slicer markups schema"},
        {R"({"@schema": "x/markups-schema-v1.0.3a.json", "markups": []})",
         "not a Slicer markups schema"},
        {R"({"@schema": "x/markups-schema-v1.0.3.json#"})", "\"markups\" array is missing"},
        {head + R"([{"coordinateSystem": "LPS"}]})", "markups[0]: the required \"type\""},
        {head + R"([{"type": "Sphere"}]})", "markups[0].type: unknown markup type 'Sphere'"},
        {head + R"([{"type": "Fiducial", "coordinateSystem": "IJK"}]})",
         "markups[0].coordinateSystem"},
        {head + R"([{"type": "Fiducial", "coordinateUnits": "um"}]})", "coordinates must be in mm"},
        {head + R"([{"type": "Fiducial", "controlPoints": [{"position": [1, 2]}]}]})",
         "markups[0].controlPoints[0].position: expected 3 numbers"},
        {head +
             R"([{"type": "Fiducial", "controlPoints": [{"position": [1, 2, 3], "positionStatus": "maybe"}]}]})",
         "controlPoints[0].positionStatus"},
        {head + R"([{"type": "Fiducial", "controlPoints": [{"label": 7}]}]})",
         "controlPoints[0].label: expected a string"},
        {head + R"([{"type": "Fiducial", "locked": "no"}]})",
         "markups[0].locked: expected true or false"},
    };
    for (const Case& c : cases) {
        const Result<std::vector<Markups>> r = parseMarkupsJson(c.text, "m.mrk.json");
        ASSERT_FALSE(r.ok()) << c.text;
        EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
        EXPECT_EQ(r.message().rfind("m.mrk.json: ", 0), 0u) << r.message();
        EXPECT_NE(r.message().find(c.expect), std::string::npos) << r.message();
    }
    // Units in the coded form are accepted, unknown members are allowed (the schema allows them).
    const Result<std::vector<Markups>> ok = parseMarkupsJson(
        head + R"([{"type": "Fiducial", "coordinateUnits": ["mm", "UCUM", "millimeter"], "extra": 1,
                    "controlPoints": [{"position": [1, 2, 3], "future": true}]}]})");
    ASSERT_TRUE(ok.ok()) << ok.message();
    EXPECT_EQ(ok->front().points.front().ras, Vector3d(-1, -2, 3));  // LPS by default
    EXPECT_FALSE(readMarkupsFile("/nonexistent/x.mrk.json").ok());
    EXPECT_EQ(readMarkupsFile("/nonexistent/x.mrk.json").error().kind, ErrorKind::Io);
}

TEST(MarkupsFile, PairsFiducialsByLabelElseByOrder) {
    Markups image = sample(MarkupsCoordinates::LPS), tracker = sample(MarkupsCoordinates::RAS);
    for (MarkupsPoint& p : tracker.points) p.ras += Vector3d(100, 0, 0);
    std::swap(tracker.points[0], tracker.points[2]);  // another order: labels pair them
    MarkupsPoint extra;
    extra.label = "F-9";
    tracker.points.push_back(extra);
    Result<FiducialPairs> p = pairFiducialLists(image, tracker);
    ASSERT_TRUE(p.ok()) << p.message();
    EXPECT_EQ(p->method, "label");
    ASSERT_EQ(p->labels.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(p->tracker[i] - p->imageRas[i], Vector3d(100, 0, 0));
    ASSERT_EQ(p->notes.size(), 1u);
    EXPECT_NE(p->notes[0].find("'F-9' is only in the tracker"), std::string::npos);

    // Other labels: paired by order, said so.
    for (std::size_t i = 0; i < tracker.points.size(); ++i) tracker.points[i].label = "P" + std::to_string(i);
    tracker.points.pop_back();
    p = pairFiducialLists(image, tracker);
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(p->method, "order");
    EXPECT_EQ(p->tracker[0], tracker.points[0].ras);

    tracker.points.pop_back();
    p = pairFiducialLists(image, tracker);
    ASSERT_FALSE(p.ok());
    EXPECT_NE(p.message().find("3 image fiducials and 2 tracker"), std::string::npos) << p.message();
}
