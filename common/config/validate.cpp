// Validation of a merged configuration: a generic pass driven by the schema's
// field options (presence, finiteness, ranges, lengths, choices), then the
// checks that relate fields to each other.
#include <cmath>
#include <set>
#include <sstream>

#include "common/config/loader.h"
#include "common/config/setup.h"
#include "common/util/format.h"

namespace holdfast::config {

namespace pb = google::protobuf;

namespace {

[[noreturn]] void fail(const LoadedConfig& lc, const FieldPath& path, const std::string& value,
                       const std::string& problem) {
  std::string msg = lc.locate(path).toString() + ": " + pathToString(path);
  if (!value.empty()) msg += " = " + value;
  msg += ": " + problem;
  throw ConfigError(msg);
}

std::string unitSuffix(const pb::FieldDescriptor* f) {
  const auto& o = f->options();
  return o.HasExtension(unit) ? " " + o.GetExtension(unit) : std::string();
}

void checkNumber(const LoadedConfig& lc, const FieldPath& path, const pb::FieldDescriptor* f,
                 double v, const std::string& text) {
  const auto& o = f->options();
  if (!std::isfinite(v)) fail(lc, path, text, "must be a finite number");
  if (o.HasExtension(gt) && !(v > o.GetExtension(gt))) {
    fail(lc, path, text, "must be greater than " + formatDouble(o.GetExtension(gt)) + unitSuffix(f));
  }
  if (o.HasExtension(min) && v < o.GetExtension(min)) {
    fail(lc, path, text, "below the minimum " + formatDouble(o.GetExtension(min)) + unitSuffix(f));
  }
  if (o.HasExtension(max) && v > o.GetExtension(max)) {
    fail(lc, path, text, "above the maximum " + formatDouble(o.GetExtension(max)) + unitSuffix(f));
  }
}

void checkScalar(const LoadedConfig& lc, const pb::Message& m, const FieldPath& path,
                 const pb::FieldDescriptor* f, int index) {
  const pb::Reflection* r = m.GetReflection();
  const bool rep = index >= 0;
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_DOUBLE: {
      const double v = rep ? r->GetRepeatedDouble(m, f, index) : r->GetDouble(m, f);
      checkNumber(lc, path, f, v, formatDouble(v));
      break;
    }
    case pb::FieldDescriptor::CPPTYPE_INT32: {
      const int v = rep ? r->GetRepeatedInt32(m, f, index) : r->GetInt32(m, f);
      checkNumber(lc, path, f, v, std::to_string(v));
      break;
    }
    case pb::FieldDescriptor::CPPTYPE_STRING: {
      const std::string v = rep ? r->GetRepeatedString(m, f, index) : r->GetString(m, f);
      const auto& o = f->options();
      if (o.HasExtension(choices)) {
        std::set<std::string> allowed;
        std::stringstream ss(o.GetExtension(choices));
        for (std::string w; std::getline(ss, w, '|');) allowed.insert(w);
        if (!allowed.count(v)) {
          fail(lc, path, quoteValue(v), "must be one of " + o.GetExtension(choices));
        }
      }
      break;
    }
    default:
      break;
  }
}

void checkMessage(const LoadedConfig& lc, const pb::Message& m, FieldPath& path) {
  const pb::Descriptor* d = m.GetDescriptor();
  const pb::Reflection* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    const auto& o = f->options();
    const bool omittable = o.GetExtension(may_omit) || f->containing_oneof() != nullptr ||
                          f->has_default_value() || (path.empty() && f->name() == "base");
    path.push_back({f, -1});
    if (f->is_repeated()) {
      const int n = r->FieldSize(m, f);
      if (n == 0 && !omittable && f->cpp_type() != pb::FieldDescriptor::CPPTYPE_MESSAGE) {
        fail(lc, path, "", "not set; it must be given in this file or in its base profile");
      }
      if (n > 0 && o.HasExtension(len) && n != o.GetExtension(len)) {
        path.back().index = 0;
        const std::string where = lc.locate(path).toString();
        path.back().index = -1;
        throw ConfigError(where + ": " + pathToString(path) + ": has " + std::to_string(n) +
                          " values, expected " + std::to_string(o.GetExtension(len)));
      }
      for (int k = 0; k < n; ++k) {
        path.back().index = k;
        if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
          checkMessage(lc, r->GetRepeatedMessage(m, f, k), path);
        } else {
          checkScalar(lc, m, path, f, k);
        }
      }
    } else if (!r->HasField(m, f)) {
      if (!omittable) fail(lc, path, "", "not set; it must be given in this file or in its base profile");
    } else if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      checkMessage(lc, r->GetMessage(m, f), path);
    } else {
      checkScalar(lc, m, path, f, -1);
    }
    path.pop_back();
  }
  for (int i = 0; i < d->oneof_decl_count(); ++i) {
    const pb::OneofDescriptor* one = d->oneof_decl(i);
    if (!r->HasOneof(m, one)) {
      std::string names;
      for (int k = 0; k < one->field_count(); ++k) {
        names += (k ? " or " : "") + one->field(k)->name();
      }
      fail(lc, path, "", "one of " + names + " must be set");
    }
  }
}

const pb::FieldDescriptor* field(const pb::Descriptor* d, const char* name) {
  const pb::FieldDescriptor* f = d->FindFieldByName(name);
  if (f == nullptr) throw ConfigError(std::string("internal: no field ") + name);
  return f;
}

void checkRelations(const LoadedConfig& lc) {
  const Config& c = lc.merged;
  const auto* dc = Config::descriptor();
  const auto* fact = field(dc, "actuation");
  const auto* da = Actuation::descriptor();

  // Allocation matrix shape / thruster geometry.
  if (c.actuation().has_matrix()) {
    const auto& mx = c.actuation().matrix();
    const FieldPath p{{fact, -1}, {field(da, "matrix"), -1},
                      {field(AllocationMatrix::descriptor(), "row_major"), 0}};
    if (mx.row_major_size() != 6 * mx.columns()) {
      throw ConfigError(lc.locate(p).toString() + ": actuation.matrix.row_major: has " +
                        std::to_string(mx.row_major_size()) + " values, expected 6 x columns = " +
                        std::to_string(6 * mx.columns()));
    }
  } else {
    const auto& th = c.actuation().geometry().thruster();
    const auto* fgeo = field(da, "geometry");
    const auto* fth = field(ThrusterGeometry::descriptor(), "thruster");
    if (th.empty() || th.size() > 16) {
      fail(lc, {{fact, -1}, {fgeo, -1}}, std::to_string(th.size()) + " thrusters",
           "a geometry needs 1 to 16 thrusters");
    }
    std::set<std::string> names;
    for (int i = 0; i < th.size(); ++i) {
      const auto& t = th[i];
      const double n = std::sqrt(t.direction(0) * t.direction(0) + t.direction(1) * t.direction(1) +
                                 t.direction(2) * t.direction(2));
      if (!(n > 1e-9)) {
        fail(lc, {{fact, -1}, {fgeo, -1}, {fth, i}, {field(Thruster::descriptor(), "direction"), 0}},
             "[0, 0, 0]", "a thruster direction must be a non-zero vector");
      }
      if ((t.position_m_size() > 0) == (t.position_arms_size() > 0)) {
        fail(lc, {{fact, -1}, {fgeo, -1}, {fth, i}}, quoteValue(t.name()),
             "give exactly one of position_m and position_arms");
      }
      if (!names.insert(t.name()).second) {
        fail(lc, {{fact, -1}, {fgeo, -1}, {fth, i}, {field(Thruster::descriptor(), "name"), -1}},
             quoteValue(t.name()), "thruster names must be unique");
      }
    }
  }

  // Plant step within one sample.
  if (c.plant().internal_step_s() > c.control().sample_period_s()) {
    fail(lc, {{field(dc, "plant"), -1}, {field(Plant::descriptor(), "internal_step_s"), -1}},
         formatDouble(c.plant().internal_step_s()),
         "must not exceed control.sample_period_s = " + formatDouble(c.control().sample_period_s()));
  }

  // Paper gains need the printed values.
  const auto& law = c.control().secondary_law();
  if (law.gains() == "paper") {
    const auto* fctl = field(dc, "control");
    const auto* flaw = field(Control::descriptor(), "secondary_law");
    for (const char* g : {"kp", "kd", "ki"}) {
      const auto* fg = field(SecondaryLaw::descriptor(), g);
      if (law.GetReflection()->FieldSize(law, fg) == 0) {
        fail(lc, {{fctl, -1}, {flaw, -1}, {fg, -1}}, "",
             "gains: \"paper\" needs kp, kd and ki (the printed values of 4.1)");
      }
    }
  }

  // The Riccati step solves the penalty formulation with analytic
  // sensitivities only: the solver this run uses (realistic_solver with
  // sensors "realistic", where it is set).
  const auto& mpc = c.control().mpc();
  const bool realistic_solver = realisticSensors(c) && mpc.has_realistic_solver();
  const std::string& solver = mpcSolverName(c);
  if (solver == "riccati" || solver == "riccati_qp") {
    const std::string quoted = quoteValue(solver) + (realistic_solver ? " (realistic_solver, sensors \"realistic\")" : "");
    const auto* fpath = field(dc, "control");
    const auto* fmpc = field(Control::descriptor(), "mpc");
    const auto* dm = Mpc::descriptor();
    if (mpc.has_bound_handling() && mpc.bound_handling() != "penalty") {
      fail(lc, {{fpath, -1}, {fmpc, -1}, {field(dm, "bound_handling"), -1}}, quoteValue(mpc.bound_handling()),
           "solver " + quoted + " needs bound_handling \"penalty\" (or solver \"tiny\" / \"problem\")");
    }
    if (mpc.has_derivatives() && mpc.derivatives() != "analytic") {
      fail(lc, {{fpath, -1}, {fmpc, -1}, {field(dm, "derivatives"), -1}}, quoteValue(mpc.derivatives()),
           "solver " + quoted + " needs derivatives \"analytic\" (or solver \"tiny\")");
    }
  }

  // Scenarios: unique names, the default exists, disturbance parameters present.
  const auto* fsc = field(dc, "scenario");
  if (c.scenario().empty()) fail(lc, {{fsc, -1}}, "", "at least one scenario is needed");
  std::set<std::string> names;
  for (int i = 0; i < c.scenario_size(); ++i) {
    const auto& s = c.scenario(i);
    const auto* ds = Scenario::descriptor();
    if (s.name().empty() || !names.insert(s.name()).second) {
      fail(lc, {{fsc, i}, {field(ds, "name"), -1}}, quoteValue(s.name()),
           "scenario names must be non-empty and unique");
    }
    for (const char* which : {"initial_eta", "setpoint_eta"}) {
      const auto* fe = field(ds, which);
      const double theta = s.GetReflection()->GetRepeatedDouble(s, fe, 4);
      if (std::abs(theta) >= 1.4) {
        fail(lc, {{fsc, i}, {fe, 4}}, formatDouble(theta),
             "pitch must stay within +-1.4 rad: the Euler-angle kinematics (7) are singular at "
             "+-pi/2 (paper E13)");
      }
    }
    // At least one control step (issue #16: a duration under one sample
    // period was accepted and ran a run of zero steps).
    if (s.duration_s() < c.control().sample_period_s()) {
      fail(lc, {{fsc, i}, {field(ds, "duration_s"), -1}}, formatDouble(s.duration_s()),
           "is shorter than one control step (control.sample_period_s = " + formatDouble(c.control().sample_period_s()) +
               "): the run would have no steps");
    }
    const auto& d = s.disturbance();
    const auto* fdist = field(ds, "disturbance");
    const auto* dd = Disturbance::descriptor();
    if (d.kind() == "gauss_markov" && (d.gm_sigma_size() == 0 || !d.has_gm_time_constant_s())) {
      fail(lc, {{fsc, i}, {fdist, -1}, {field(dd, "kind"), -1}}, "\"gauss_markov\"",
           "needs gm_sigma and gm_time_constant_s");
    }
    if (d.kind() == "sinusoidal" && (d.sin_amplitude_size() == 0 || !d.has_sin_period_s())) {
      fail(lc, {{fsc, i}, {fdist, -1}, {field(dd, "kind"), -1}}, "\"sinusoidal\"",
           "needs sin_amplitude and sin_period_s");
    }
  }
  if (!names.count(c.default_scenario())) {
    fail(lc, {{field(dc, "default_scenario"), -1}}, quoteValue(c.default_scenario()),
         "no scenario has this name");
  }
}

std::string stepsText(double steps) {
  return steps < 9e18 ? std::to_string(static_cast<long long>(steps)) : formatShort(steps);
}

// The limits of RunWork, for every scenario.
void checkWork(const LoadedConfig& lc) {
  const Config& c = lc.merged;
  const auto* dc = Config::descriptor();
  const auto* fctl = field(dc, "control");
  const auto* fmpc = field(Control::descriptor(), "mpc");
  for (int i = 0; i < c.scenario_size(); ++i) {
    const RunWork w = runWork(c, c.scenario(i));
    const auto* ds = Scenario::descriptor();
    if (w.memory_bytes > kMaxRunMemoryBytes) {
      fail(lc, {{field(dc, "scenario"), i}, {field(ds, "duration_s"), -1}}, formatDouble(c.scenario(i).duration_s()) + " s",
           "at control.sample_period_s = " + formatDouble(c.control().sample_period_s()) + " s this is " +
               stepsText(w.steps) + " steps, and a run holds about " +
               formatShort(w.memory_bytes / (1 << 30)) + " GiB for them (at most " +
               formatDouble(kMaxRunMemoryBytes / (1 << 30)) + " GiB): shorten the scenario or lengthen the sample period");
    }
    if (w.compute_worst_s > kMaxRunComputeS) {
      const auto& m = c.control().mpc();
      fail(lc, {{fctl, -1}, {fmpc, -1}, {field(Mpc::descriptor(), "max_iterations"), -1}},
           std::to_string(m.max_iterations()),
           "with horizon " + std::to_string(m.horizon()) + ", one solve can take up to " + formatShort(w.solve_worst_s) +
               " s (the modelled solve time, control.mpc.modelled_iteration_s), so scenario " + quoteValue(c.scenario(i).name()) +
               "'s " + stepsText(w.steps) + " steps can take " + formatShort(w.compute_worst_s / 3600) +
               " h (at most " + formatDouble(kMaxRunComputeS / 3600) + " h): lower max_iterations or horizon, or shorten the scenario");
    }
  }
}

}  // namespace

RunWork runWork(const Config& c, const Scenario& s) {
  RunWork w;
  const double dt = c.control().sample_period_s();
  w.steps = dt > 0 ? std::ceil(s.duration_s() / dt) : 0.0;
  control::ControllerKind kind;
  w.optimizer = control::parseControllerKind(c.control().controller(), &kind) && control::usesOptimizer(kind);
  if (w.optimizer) {
    const auto& m = c.control().mpc();
    int thrusters = 0;
    try {
      thrusters = actuators(c).count();
    } catch (const ConfigError&) {
      thrusters = 6;  // a broken actuation section is named by its own check
    }
    control::SolveTimeModel model;
    model.iteration_s = m.modelled_iteration_s();
    model.size_exponent = m.modelled_size_exponent();
    w.solve_worst_s = model.at(m.max_iterations(), m.horizon(), thrusters);
  }
  w.compute_worst_s = w.steps * w.solve_worst_s;
  w.memory_bytes = w.steps * kStepBytes;
  return w;
}

void validate(const LoadedConfig& loaded) {
  FieldPath path;
  checkMessage(loaded, loaded.merged, path);
  checkRelations(loaded);
  checkWork(loaded);
}

}  // namespace holdfast::config
