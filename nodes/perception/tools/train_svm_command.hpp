#pragma once

// `navgraph train-svm`: the human classifier of paper Sec. 4.1 trained on labelled
// clusters of simulated logs and scored on other (held-out) simulated logs.

#include <cstdint>
#include <string>
#include <vector>

#include "navgraph/cli/command.hpp"

namespace navgraph::cli {

struct TrainSvmArgs {
  std::vector<std::string> train_logs;
  std::vector<std::string> test_logs;
  std::string out_dir = "out/perception/svm";
  std::string model;  // where to write the model; "" = <out_dir>/human_svm.yml.gz
  int every = 2;      // use every n-th revolution (consecutive ones are near duplicates)
  int max_samples = 4000;
  uint64_t seed = 1;
  bool quiet = false;
};

// Exit codes as the CLI's: 0 ok, 1 failed, 2 usage/input errors, 4 output failed.
int RunTrainSvm(const TrainSvmArgs& args);

// The `train-svm` verb (registered by the domain).
cli::CommandSpec TrainSvmCommand();

}  // namespace navgraph::cli
