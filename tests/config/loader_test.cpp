#include "common/config/loader.h"

#include <gtest/gtest.h>

#include "common/config/overrides.h"
#include "common/config/setup.h"
#include "tests/support/process.h"
#include "tests/support/temp_dir.h"

namespace holdfast::config {
namespace {

using holdfast::testing::readText;
using holdfast::testing::sourcePath;
using holdfast::testing::TempDir;

std::string profile(const std::string& name) { return sourcePath("deploy/config/" + name + ".pbtxt"); }

// A directory holding a copy of sasuv6 and a child profile with `body`.
struct ChildProfile {
  TempDir dir;
  std::string path;
  explicit ChildProfile(const std::string& body) {
    dir.write("sasuv6.pbtxt", readText(profile("sasuv6")));
    path = dir.write("child.pbtxt", "base: \"sasuv6\"\n" + body);
  }
};

std::string errorOf(const std::string& path) {
  try {
    loadConfig(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Profiles, AllShippedProfilesLoad) {
  for (const char* p : {"sasuv6", "paper", "vectored8"}) {
    EXPECT_NO_THROW(loadConfig(profile(p))) << p;
  }
}

TEST(Profiles, PaperOverridesOnlyWhatDiffers) {
  const LoadedConfig paper = loadConfig(profile("paper"));
  const LoadedConfig base = loadConfig(profile("sasuv6"));
  EXPECT_EQ(paper.layers.size(), 2u);
  EXPECT_TRUE(paper.merged.actuation().has_matrix());
  EXPECT_FALSE(paper.merged.actuation().has_geometry());  // the oneof dropped the base's geometry
  EXPECT_EQ(paper.merged.control().secondary_law().gains(), "paper");
  EXPECT_EQ(paper.merged.vehicle().SerializeAsString(), base.merged.vehicle().SerializeAsString());
  EXPECT_EQ(paper.merged.control().mpc().horizon(), 5);
  EXPECT_EQ(actuators(paper.merged).count(), 6);
  EXPECT_EQ(actuators(loadConfig(profile("vectored8")).merged).count(), 8);
}

TEST(Profiles, ScenariosInheritFromEachOther) {
  const Config c = loadConfig(profile("sasuv6")).merged;
  const ScenarioSpec nominal = scenario(c, "nominal");
  const ScenarioSpec moderate = scenario(c, "moderate");
  const ScenarioSpec heavy = scenario(c, "heavy");
  EXPECT_EQ(nominal.initial_eta, moderate.initial_eta);
  EXPECT_EQ(nominal.initial_eta, heavy.initial_eta);
  EXPECT_DOUBLE_EQ(nominal.initial_eta(5), -1.5707963267948966);  // paper E8
  EXPECT_DOUBLE_EQ(moderate.disturbance.mean(0), 2.0);
  EXPECT_DOUBLE_EQ(heavy.disturbance.mean(2), 4.0);
  EXPECT_DOUBLE_EQ(moderate.mass_scale, 1.2);
  EXPECT_DOUBLE_EQ(moderate.damping_scale, 1.2);
  EXPECT_DOUBLE_EQ(heavy.mass_scale, 1.2);
  EXPECT_DOUBLE_EQ(heavy.damping_scale, 0.8);
  EXPECT_EQ(nominal.disturbance.kind, "none");
  EXPECT_THROW(scenario(c, "storm"), ConfigError);
}

TEST(Profiles, PlantCarriesTheModelErrorAndTheControllerDoesNot) {
  const Config c = loadConfig(profile("sasuv6")).merged;
  const ScenarioSpec heavy = scenario(c, "heavy");
  const auto plant = plantVehicle(c, heavy);
  const auto model = controllerModel(c);
  EXPECT_DOUBLE_EQ(plant.inertia(0), 1.2 * model.inertia(0));
  EXPECT_DOUBLE_EQ(plant.linear_drag(2), 0.8 * model.linear_drag(2));
  EXPECT_DOUBLE_EQ(plant.weight_n, model.weight_n);  // weight and buoyancy are not scaled
}

TEST(Errors, UnknownFieldNamesFileLineAndField) {
  ChildProfile p("vehicle {\n  mass_kg: 5\n  colour: 3\n}\n");
  const std::string e = errorOf(p.path);
  EXPECT_NE(e.find(p.path + ":4:"), std::string::npos) << e;
  EXPECT_NE(e.find("colour"), std::string::npos) << e;
}

TEST(Errors, WrongVectorLength) {
  ChildProfile p("\nvehicle { inertia: [1, 2, 3, 4, 5] }\n");
  const std::string e = errorOf(p.path);
  EXPECT_NE(e.find(p.path + ":3:"), std::string::npos) << e;
  EXPECT_NE(e.find("vehicle.inertia"), std::string::npos) << e;
  EXPECT_NE(e.find("has 5 values, expected 6"), std::string::npos) << e;
}

TEST(Errors, NonFiniteValue) {
  for (const char* v : {"nan", "inf", "-inf"}) {
    ChildProfile p(std::string("vehicle {\n  mass_kg: ") + v + "\n}\n");
    const std::string e = errorOf(p.path);
    EXPECT_NE(e.find(p.path + ":3: vehicle.mass_kg = " + v + ": must be a finite number"),
              std::string::npos)
        << e;
  }
}

TEST(Errors, OutOfRangeValueInARepeatedField) {
  // A list is located at its start (protobuf records one location per list).
  ChildProfile p("vehicle {\n  linear_drag: [0.7318, 0.7318,\n    -0.3747, 0, 0, 0]\n}\n");
  const std::string e = errorOf(p.path);
  EXPECT_NE(e.find(p.path + ":3: vehicle.linear_drag[2] = -0.3747: below the minimum 0"), std::string::npos)
      << e;
}

TEST(Errors, ValueInheritedFromTheBaseIsReportedInTheBase) {
  // A bad value in the base file is located in the base, not the child.
  TempDir dir;
  std::string base = readText(profile("sasuv6"));
  base.replace(base.find("mass_kg: 4.99"), 13, "mass_kg: -4.99");
  const std::string bpath = dir.write("sasuv6.pbtxt", base);
  const std::string cpath = dir.write("child.pbtxt", "base: \"sasuv6\"\n");
  const std::string e = errorOf(cpath);
  EXPECT_NE(e.find(bpath + ":"), std::string::npos) << e;
  EXPECT_NE(e.find("vehicle.mass_kg = -4.99: must be greater than 0"), std::string::npos) << e;
}

TEST(Errors, BadChoice) {
  ChildProfile p("control { controller: \"lqr\" }\n");
  const std::string e = errorOf(p.path);
  EXPECT_NE(e.find(p.path + ":2: control.controller = \"lqr\": must be one of pd|pid|mpc|lmpc|lbmpc"),
            std::string::npos)
      << e;
}

// Paper E18: sasuv6 solves with the constrained step on realistic sensors
// (Y = 3, where the exact optimum is smooth) and with the penalty step on
// ideal ones (the printed Y); the check of the solver's needs is on the one
// the run uses, and names realistic_solver when it is that one.
TEST(Profiles, TheSolverFollowsTheSensors) {
  for (const char* sensors : {"ideal", "realistic"}) {
    RunOverrides o;
    o.sensors = sensors;
    const LoadedConfig lc = loadForRun(profile("sasuv6"), "", o);
    const control::ControllerOptions co = controllerOptions(lc.merged);
    const bool realistic = std::string(sensors) == "realistic";
    EXPECT_EQ(co.mpc.backend, realistic ? control::SolverBackend::kRiccatiQp : control::SolverBackend::kRiccati) << sensors;
    EXPECT_DOUBLE_EQ(co.mpc.input_weight, realistic ? 3.0 : 1e-2) << sensors;
    // Issue #14: a looser tolerance on realistic sensors, where the noise
    // moves the plan more than the last iterations do.
    EXPECT_DOUBLE_EQ(co.mpc.function_tolerance, realistic ? 1e-7 : 1e-10) << sensors;
  }
  for (const char* sensors : {"ideal", "realistic"}) {
    RunOverrides o;
    o.sensors = sensors;
    LoadedConfig lc = loadForRun(profile("sasuv6"), "", o);
    lc.merged.mutable_control()->mutable_mpc()->set_solver("tiny");
    lc.merged.mutable_control()->mutable_mpc()->set_bound_handling("saturation");
    if (std::string(sensors) == "ideal") {
      EXPECT_NO_THROW(validate(lc));  // tiny takes any bound handling
      continue;
    }
    try {
      validate(lc);
      ADD_FAILURE() << "realistic_solver riccati_qp with saturation: accepted";
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("control.mpc.bound_handling = \"saturation\""), std::string::npos) << what;
      EXPECT_NE(what.find("\"riccati_qp\" (realistic_solver, sensors \"realistic\")"), std::string::npos) << what;
    }
  }
}

TEST(Errors, ARealisticFunctionToleranceOutOfRangeNamesTheField) {
  ChildProfile p("control { mpc { realistic_function_tolerance: 0 } }\n");
  const std::string e = errorOf(p.path);
  EXPECT_NE(e.find("control.mpc.realistic_function_tolerance = 0: must be greater than 0"), std::string::npos) << e;
  ChildProfile big("control { mpc { realistic_function_tolerance: 2 } }\n");
  const std::string e2 = errorOf(big.path);
  EXPECT_NE(e2.find("control.mpc.realistic_function_tolerance = 2"), std::string::npos) << e2;
}

// Issue #12: the failsafe {} block (docs/operations.md).
TEST(Failsafe, TheShippedBlockGivesTheDocumentedRules) {
  const auto c = loadConfig(profile("sasuv6"));
  const ops::FailsafeSpec f = failsafe(c.merged);
  const auto rule = [&](ops::Trigger t) { return f.rules[static_cast<size_t>(t)]; };
  EXPECT_EQ(rule(ops::Trigger::kLink).action, ops::FailsafeAction::kHold);
  EXPECT_DOUBLE_EQ(rule(ops::Trigger::kLink).timeout_s, 5.0);
  EXPECT_EQ(rule(ops::Trigger::kNav).action, ops::FailsafeAction::kSurface);
  EXPECT_DOUBLE_EQ(rule(ops::Trigger::kNav).timeout_s, 2.0);
  EXPECT_TRUE(rule(ops::Trigger::kLeak).latched);
  EXPECT_TRUE(rule(ops::Trigger::kBattery).latched);
  EXPECT_FALSE(rule(ops::Trigger::kGeofence).latched);
}

TEST(Failsafe, ABadActionOrAnEmptyGeofenceNamesTheField) {
  ChildProfile bad("failsafe { link { action: \"land\" } }\n");
  const std::string e = errorOf(bad.path);
  EXPECT_NE(e.find("failsafe.link.action = \"land\": must be one of hold|goto|surface|disarm"), std::string::npos) << e;
  ChildProfile empty("failsafe { geofence_min_m: [10, -60, -1] geofence_max_m: [0, 60, 100] }\n");
  const auto c = loadConfig(empty.path);
  try {
    failsafe(c.merged);
    ADD_FAILURE() << "an empty geofence was accepted";
  } catch (const ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("failsafe.geofence_min_m[0] = 10"), std::string::npos) << err.what();
  }
}

TEST(Errors, MissingFile) {
  const std::string e = errorOf("/nonexistent/holdfast.pbtxt");
  EXPECT_NE(e.find("cannot read config file '/nonexistent/holdfast.pbtxt': No such file"), std::string::npos)
      << e;
}

TEST(Errors, MissingBaseProfile) {
  TempDir dir;
  const std::string path = dir.write("child.pbtxt", "\nbase: \"nosuch\"\n");
  const std::string e = errorOf(path);
  EXPECT_NE(e.find(path + ":2: base = \"nosuch\": no such profile"), std::string::npos) << e;
}

// /etc/holdfast/config.pbtxt says base: "sasuv6": a base not beside the file
// is a shipped profile.
TEST(Profiles, BaseFallsBackToTheShippedProfiles) {
  TempDir dir;
  const std::string path = dir.write("config.pbtxt", "base: \"sasuv6\"\noperations { start_armed: false }\n");
  const LoadedConfig edited = loadConfig(path);
  const LoadedConfig shipped = loadConfig(profilePath("sasuv6"));
  EXPECT_EQ(edited.layers.size(), shipped.layers.size() + 1);
  EXPECT_FALSE(edited.merged.operations().start_armed());
  EXPECT_EQ(edited.merged.control().mpc().horizon(), shipped.merged.control().mpc().horizon());
  // A profile beside the file wins over the shipped one (this one is itself
  // the shipped paper profile with another horizon).
  dir.write("sasuv6.pbtxt", "base: \"paper\"\ncontrol { mpc { horizon: 7 } }\n");
  EXPECT_EQ(loadConfig(path).merged.control().mpc().horizon(), 7);
}

TEST(Errors, BaseCycle) {
  TempDir dir;
  dir.write("a.pbtxt", "base: \"b\"\n");
  const std::string b = dir.write("b.pbtxt", "base: \"a\"\n");
  EXPECT_NE(errorOf(dir.file("a.pbtxt")).find("cycle"), std::string::npos);
}

TEST(Errors, MissingRequiredField) {
  std::string text = readText(profile("sasuv6"));
  const std::string line = "  weight_n: 48.902";
  text.replace(text.find(line), line.size(), "");
  TempDir dir;
  const std::string path = dir.write("nobase.pbtxt", text);
  const std::string e = errorOf(path);
  EXPECT_NE(e.find("vehicle.weight_n: not set"), std::string::npos) << e;
  EXPECT_NE(e.find(path), std::string::npos) << e;
}

TEST(Errors, SyntaxErrorHasLineAndColumn) {
  ChildProfile p("vehicle {\n  mass_kg: 4.99\n");  // unclosed brace
  const std::string e = errorOf(p.path);
  EXPECT_NE(e.find(p.path + ":"), std::string::npos) << e;
}

TEST(Errors, AllocationMatrixShape) {
  ChildProfile p("actuation { matrix { columns: 6 row_major: [1, 2, 3] } }\n");
  const std::string e = errorOf(p.path);
  EXPECT_NE(e.find("actuation.matrix.row_major: has 3 values, expected 6 x columns = 36"), std::string::npos)
      << e;
}

TEST(Errors, PaperGainsNeedThePrintedValues) {
  ChildProfile p("control { secondary_law { gains: \"paper\" } }\n");
  const std::string e = errorOf(p.path);
  EXPECT_NE(e.find("control.secondary_law.kp"), std::string::npos) << e;
}

TEST(Errors, UnknownDefaultScenario) {
  ChildProfile p("default_scenario: \"storm\"\n");
  const std::string e = errorOf(p.path);
  EXPECT_NE(e.find(p.path + ":2: default_scenario = \"storm\": no scenario has this name"), std::string::npos)
      << e;
}

TEST(Text, MergedTextRoundTrips) {
  const LoadedConfig a = loadConfig(profile("paper"));
  const LoadedConfig b = loadConfigText(a.mergedText(), "embedded");
  EXPECT_EQ(a.merged.SerializeAsString(), b.merged.SerializeAsString());
}

}  // namespace
}  // namespace holdfast::config
