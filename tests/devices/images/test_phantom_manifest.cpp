// phantom.json read back (devices/phantom/Phantom.h, readPhantomManifest): the manifest
// devices/images/PhantomFiles.h writes gives the design again (placement, lesion, fiducials,
// plan, grid), an oblique one too; a broken manifest is refused naming the field.
#include <gtest/gtest.h>

#include "devices/files/ScenarioFile.h"
#include "devices/images/PhantomFiles.h"
#include "devices/phantom/Phantom.h"

using namespace vrcm;

TEST(PhantomManifest, ReadsBackTheDesignItWasWrittenFrom) {
    for (const char* name : {"default", "table1-set2"}) {
        PhantomOptions o;
        o.seed = 7;
        o.obliqueDeg = std::string(name) == "default" ? 0.0 : 25.0;
        o.spacingMm = Vector3d(1.5, 2.0, 2.5);
        const PhantomDesign d = designPhantom(loadScenario(name), o).value();
        const Result<PhantomDesign> r = parsePhantomManifest(phantomManifestJson(d, 0.5));
        ASSERT_TRUE(r.ok()) << r.message();
        EXPECT_EQ(r->scenario, d.scenario);
        EXPECT_EQ(r->options.seed, 7u);
        EXPECT_DOUBLE_EQ(r->options.obliqueDeg, o.obliqueDeg);
        EXPECT_LT((r->options.spacingMm - o.spacingMm).norm(), 1e-12);
        EXPECT_LT((r->imageToTracker.matrix() - d.imageToTracker.matrix()).norm(), 1e-12) << name;
        EXPECT_LT((r->lesionCentreRas - d.lesionCentreRas).norm(), 1e-12);
        EXPECT_DOUBLE_EQ(r->lesionRadiusMm, d.lesionRadiusMm);
        EXPECT_LT((r->entryRas - d.entryRas).norm(), 1e-12);
        EXPECT_LT((r->targetRas - d.targetRas).norm(), 1e-12);
        EXPECT_LT((r->boxCentreRas - d.boxCentreRas).norm(), 1e-12);
        EXPECT_LT((r->boxSizeMm - d.boxSizeMm).norm(), 1e-12);
        EXPECT_DOUBLE_EQ(r->hu.lesion, d.hu.lesion);
        ASSERT_EQ(r->fiducials.size(), d.fiducials.size());
        for (std::size_t i = 0; i < d.fiducials.size(); ++i) {
            EXPECT_EQ(r->fiducials[i].label, d.fiducials[i].label);
            EXPECT_LT((r->fiducials[i].ras - d.fiducials[i].ras).norm(), 1e-12);
        }
        EXPECT_EQ(r->grid.size, d.grid.size);
        EXPECT_LT((r->grid.ijkToLps() - d.grid.ijkToLps()).norm(), 1e-9) << name;
        EXPECT_TRUE(r->grid.voxels.empty());
    }
}

TEST(PhantomManifest, ABrokenManifestIsRefusedNamingTheField) {
    const PhantomDesign d = designPhantom(loadScenario("default")).value();
    std::string text = phantomManifestJson(d, 0.5);
    const auto refused = [](const std::string& t, const std::string& want) {
        const Result<PhantomDesign> r = parsePhantomManifest(t, "p/phantom.json");
        ASSERT_FALSE(r.ok()) << want;
        EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
        EXPECT_NE(r.message().find(want), std::string::npos) << r.message();
        EXPECT_NE(r.message().find("p/phantom.json"), std::string::npos) << r.message();
    };
    std::string noLesion = text;
    noLesion.replace(noLesion.find("\"centre_ras_mm\"", noLesion.find("\"lesion\": {")), 15,
                     "\"centre_ras_xx\"");
    refused(noLesion, "lesion.centre_ras_mm: missing");
    std::string badAngle = text;
    badAngle.replace(badAngle.find("\"angle_deg\""), 11, "\"angle_rad\"");
    refused(badAngle, "image_to_tracker.rotation.angle_deg");
    refused("[1, 2]", "expected a JSON object");
    refused("{", "p/phantom.json");
    EXPECT_EQ(readPhantomManifest("/nonexistent/folder").error().kind, ErrorKind::Io);
}
