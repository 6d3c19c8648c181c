#include "optimize_command.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "mapping/pose_graph.hpp"
#include "mapping/pose_graph_io.hpp"

namespace navgraph::cli {
namespace {

using nlohmann::json;
namespace mp = navgraph::mapping;

json SummaryJson(const OptimizeArgs& args, const mp::G2oFile& file, const mp::Summary& s,
                 double read_seconds) {
  json iterations = json::array();
  for (const auto& it : s.per_iteration) {
    iterations.push_back({{"iteration", it.iteration},
                          {"chi2", it.chi2},
                          {"robust_cost", it.robust_cost},
                          {"lambda", it.lambda},
                          {"step", it.step_norm},
                          {"accepted", it.accepted},
                          {"seconds", it.seconds}});
  }
  return {{"input", args.input},
          {"dimension", s.dimension},
          {"vertices", s.vertices},
          {"edges", s.edges},
          {"chained_vertices", file.chained_vertices},
          {"method", args.method},
          {"robust", args.robust},
          {"robust_delta", args.robust_delta},
          {"initial_chi2", s.initial_chi2},
          {"final_chi2", s.final_chi2},
          {"initial_robust_cost", s.initial_robust_cost},
          {"final_robust_cost", s.final_robust_cost},
          {"iterations", s.iterations},
          {"factorizations", s.factorizations},
          {"seconds", s.seconds},
          {"linear_solver_seconds", s.linear_solver_seconds},
          {"read_seconds", read_seconds},
          {"termination", mp::ToString(s.termination)},
          {"converged", s.converged()},
          {"message", s.message},
          {"per_iteration", std::move(iterations)}};
}

}  // namespace

namespace {

cli::CommandAction SetupOptimize(CLI::App& cmd) {
  auto args = std::make_shared<OptimizeArgs>();
  cmd.add_option("input", args->input, "g2o file (VERTEX_SE2/EDGE_SE2 or VERTEX_SE3:QUAT/...)")
      ->required();
  cmd.add_option("--out", args->output, "Write the optimised graph to this g2o file");
  cmd.add_option("--method", args->method, "gn (default) or lm")
      ->check(CLI::IsMember({"gn", "lm"}));
  cmd.add_flag("--lm-diagonal", args->lm_diagonal_scaling,
               "LM: damp with lambda*diag(H) (Marquardt) instead of lambda*I");
  cmd.add_option("--max-iterations", args->max_iterations, "Iteration limit (default 100)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--robust", args->robust, "Robust kernel on every edge: none, huber, cauchy")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}));
  cmd.add_option("--robust-delta", args->robust_delta,
                 "The kernel's width, in units of sqrt(chi2) (default 1)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--initial-guess", args->initial_guess,
                 "For files without vertices: bfs (breadth-first spanning tree, default) or "
                 "odometry (i -> i+1 edges first)")
      ->check(CLI::IsMember({"bfs", "odometry"}));
  cmd.add_option("--summary-json", args->summary_json,
                 "Write the summary (and per-iteration chi2) as JSON");
  cmd.add_flag("-q,--quiet", args->quiet, "Print nothing but errors");
  return [args](const cli::CommandContext&) { return RunOptimize(*args); };
}

}  // namespace

cli::CommandSpec OptimizeCommand() {
  return {"optimize",
          "Optimise a pose graph (paper Sec. 5.1) from a g2o file (SE2 or SE3): Gauss-Newton or "
          "Levenberg-Marquardt on the sparse information matrix",
          SetupOptimize};
}

int RunOptimize(const OptimizeArgs& args) {
  mp::G2oFile file;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    mp::G2oReadOptions read;
    read.initial_guess = args.initial_guess == "odometry" ? mp::InitialGuess::kOdometry
                                                          : mp::InitialGuess::kBreadthFirst;
    file = mp::ReadG2o(args.input, read);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "navgraph optimize: %s\n", e.what());
    return 2;
  }
  const double read_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  mp::OptimizerOptions options;
  options.method = args.method == "lm" ? mp::Method::kLevenbergMarquardt : mp::Method::kGaussNewton;
  options.max_iterations = args.max_iterations;
  options.lm_diagonal_scaling = args.lm_diagonal_scaling;
  mp::RobustKernel kernel;
  if (args.robust == "huber") kernel = mp::RobustKernel::Huber(args.robust_delta);
  if (args.robust == "cauchy") kernel = mp::RobustKernel::Cauchy(args.robust_delta);
  if (const std::string bad = options.Validate(); !bad.empty()) {
    std::fprintf(stderr, "navgraph optimize: %s\n", bad.c_str());
    return 2;
  }
  mp::Summary summary;
  if (file.dimension == 2) {
    file.graph2d.SetAllKernels(kernel);
    summary = file.graph2d.Optimize(options);
  } else {
    file.graph3d.SetAllKernels(kernel);
    summary = file.graph3d.Optimize(options);
  }

  if (!args.quiet) {
    std::printf("file:          %s\n", args.input.c_str());
    std::printf("dimension:     %s\n", summary.dimension == 2 ? "SE2" : "SE3");
    std::printf("vertices:      %d (%d chained from edges%s)\n", summary.vertices,
                file.chained_vertices,
                file.fixed.empty() ? "; gauge: the first vertex fixed" : "; gauge: FIX vertices");
    std::printf("edges:         %d\n", summary.edges);
    std::printf("method:        %s, robust kernel %s\n",
                args.method == "lm" ? "Levenberg-Marquardt" : "Gauss-Newton", args.robust.c_str());
    std::printf("initial chi2:  %.10g\n", summary.initial_chi2);
    std::printf("final chi2:    %.10g\n", summary.final_chi2);
    if (args.robust != "none")
      std::printf("robust cost:   %.10g -> %.10g\n", summary.initial_robust_cost,
                  summary.final_robust_cost);
    std::printf("iterations:    %d (%d factorisations)\n", summary.iterations,
                summary.factorizations);
    std::printf("time:          %.4f s (linear solver %.4f s; reading %.4f s)\n", summary.seconds,
                summary.linear_solver_seconds, read_seconds);
    std::printf("termination:   %s (%s)\n", mp::ToString(summary.termination),
                summary.message.c_str());
  }

  int code = summary.termination == mp::Termination::kLinearSolverFailed ||
                     summary.termination == mp::Termination::kDiverged
                 ? 1
                 : 0;
  if (code == 1) {
    std::fprintf(stderr, "navgraph optimize: %s: %s\n", mp::ToString(summary.termination),
                 summary.message.c_str());
  }
  try {
    if (!args.output.empty()) {
      if (file.dimension == 2) {
        mp::WriteG2o(args.output, file.graph2d);
      } else {
        mp::WriteG2o(args.output, file.graph3d);
      }
    }
    if (!args.summary_json.empty()) {
      std::ofstream out(args.summary_json);
      out << SummaryJson(args, file, summary, read_seconds).dump(2) << "\n";
      out.close();
      if (!out) throw std::runtime_error(args.summary_json + ": cannot write the summary");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "navgraph optimize: %s\n", e.what());
    return 4;
  }
  return code;
}

}  // namespace navgraph::cli
