// A run's outputs: the per-step CSV and the summary (text and one JSON object
// with the field names of architecture.md, "Results a run reports").
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "common/sim/metrics.h"

namespace holdfast::sim {

struct RunInfo {
  std::string run_id;
  std::string mode = "sim";   // sim | sil
  std::string config_file;
  std::string profile;
  std::string scenario;
  std::string controller;
  std::string feedforward;
  int horizon = 0;
  double u_max = 0.0;
  double u_min = 0.0;                 // the most negative thrust limit (t200: reverse is weaker)
  std::vector<std::string> thruster_names;
  double paper_lbmpc_settle_s = 0.0;
  std::string output_dir;
  std::string sensors = "ideal";      // issue #11: the sensor suite
  std::string thrusters = "ideal";    // and the thrust model
  std::string solver;                 // the MPC laws' solver (control.mpc); empty for PD and PID
  std::vector<std::string> injections;
};

void writeCsv(std::ostream& out, const std::vector<StepRecord>& steps, const std::vector<std::string>& thruster_names);

// One top-level JSON object; `extra` (already-encoded "key":value pairs, no
// braces) is appended for mode-specific fields (sil: processes, DDS figures).
std::string summaryJson(const RunInfo& info, const Metrics& m, const std::string& extra = "");
std::string summaryText(const RunInfo& info, const Metrics& m);

}  // namespace holdfast::sim
