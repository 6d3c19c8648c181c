// The engine's own verbs: run, record, validate, nodes, graph, info. Exit codes in
// navgraph/cli/command.hpp and docs/cli.md.

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <thread>

#include "navgraph/base/atomic_file.hpp"
#include "navgraph/cli/command.hpp"
#include "navgraph/engine/graph_spec.hpp"
#include "navgraph/engine/registry.hpp"
#include "navgraph/engine/runtime.hpp"
#include "navgraph/log/mcap.hpp"
#include "navgraph/log/player.hpp"
#include "navgraph/log/recorder.hpp"

namespace navgraph::cli {
namespace {

namespace fs = std::filesystem;
namespace ng = navgraph::engine;

// The graph variables: ${out} from --out, then every --set NAME=VALUE (so --set out=DIR
// wins). nullopt, with a message, when a --set has no '='.
std::optional<ng::LoadOptions> MakeLoadOptions(const std::vector<std::string>& sets,
                                               const std::string& out_dir) {
  ng::LoadOptions options;
  options.vars["out"] = out_dir;
  for (const auto& s : sets) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::cerr << "navgraph: --set expects NAME=VALUE, got '" << s << "'\n";
      return std::nullopt;
    }
    options.vars[s.substr(0, eq)] = s.substr(eq + 1);
  }
  return options;
}

// Loads a graph and prints every error; returns nullopt when invalid.
std::optional<ng::GraphSpec> Load(const std::string& file, const ng::Registry& registry,
                                  const ng::LoadOptions& options) {
  ng::LoadResult result = ng::LoadGraphFile(file, registry, options);
  for (const auto& d : result.errors) std::cerr << d.ToString() << "\n";
  if (!result.ok()) {
    std::cerr << file << ": " << result.errors.size() << " error"
              << (result.errors.size() == 1 ? "" : "s") << "\n";
    return std::nullopt;
  }
  return std::move(result.graph);
}

struct RunArgs {
  std::string graph_file;
  std::vector<std::string> sets;
  std::string out_dir = "out";
  int threads = 0;
  bool profile = false;
  bool quiet = false;
  // Recording.
  std::string record_file;
  std::vector<std::string> record_ports;
  std::string compression;  // "" = the graph's record.compression (default zstd)
  // Replay.
  std::string replay_log;
  double rate = 1.0;
  bool fast = false;
  double start_s = 0.0, duration_s = 0.0;
  bool loop = false;
  // `navgraph record`: run the source nodes alone.
  bool sources_only = false;
  double stop_after_s = 0.0;
};

// The ports to record: --record-port, else the graph's record.ports, else every output
// of every source node. Errors are printed; nullopt then.
std::optional<std::vector<navgraph::log::RecordedPort>> RecordedPorts(const ng::GraphSpec& graph,
                                                                      const RunArgs& args) {
  std::vector<std::pair<std::string, std::string>> names;
  for (const auto& p : args.record_ports) {
    const size_t dot = p.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == p.size()) {
      std::cerr << "navgraph: --record-port expects NODE.PORT, got '" << p << "'\n";
      return std::nullopt;
    }
    const std::pair<std::string, std::string> name{p.substr(0, dot), p.substr(dot + 1)};
    if (std::find(names.begin(), names.end(), name) != names.end()) {
      std::cerr << "navgraph: --record-port " << p << " is given twice\n";
      return std::nullopt;
    }
    names.push_back(name);
  }
  if (names.empty()) {
    for (const auto& p : graph.record.ports) names.emplace_back(p.node, p.port);
  }
  if (names.empty()) {
    for (const auto& n : graph.nodes) {
      if (!n.type->is_source()) continue;
      for (const auto& port : n.type->outputs) names.emplace_back(n.name, port.name);
    }
  }
  std::vector<navgraph::log::RecordedPort> ports;
  for (const auto& [node, port] : names) {
    const ng::NodeSpec* spec = graph.FindNode(node);
    const int index = spec ? spec->type->OutputIndex(port) : -1;
    if (index < 0) {
      std::cerr << "navgraph: cannot record " << node << "." << port << ": "
                << (spec ? "node '" + node + "' has no output port '" + port + "'"
                         : "no node '" + node + "'")
                << "\n";
      return std::nullopt;
    }
    ports.push_back({node, port, spec->type->outputs[index].type});
  }
  return ports;
}

int Run(const RunArgs& args, const CommandContext& context) {
  const ng::Registry& registry = context.nodes;
  const auto options = MakeLoadOptions(args.sets, args.out_dir);
  if (!options) return kUsage;
  const std::string out = options->vars.at("out");  // --set out=DIR means --out DIR
  auto graph = Load(args.graph_file, registry, *options);
  if (!graph) return kInvalidGraph;
  if (args.sources_only) {
    // `navgraph record`: the drivers alone, nothing downstream.
    std::erase_if(graph->nodes, [](const ng::NodeSpec& n) { return !n.type->is_source(); });
    graph->edges.clear();
    graph->record.ports.clear();
    if (graph->nodes.empty()) {
      std::cerr << "navgraph: " << args.graph_file << " has no source nodes to record\n";
      return kInvalidGraph;
    }
  }

  ng::RunOptions run;
  run.threads = args.threads;
  run.profile = args.profile;
  run.progress = !args.quiet && ::isatty(STDERR_FILENO);
  run.stop_flag = context.stop;

  // Replay: the source nodes that have channels in the log become players.
  if (!args.replay_log.empty()) {
    navgraph::log::ReplayOptions replay;
    replay.rate = args.fast ? 0.0 : args.rate;
    replay.start_s = args.start_s;
    replay.duration_s = args.duration_s;
    replay.loop = args.loop;
    navgraph::log::ReplayPlan plan;
    try {
      plan = navgraph::log::PlanReplay(args.replay_log, *graph, replay);
    } catch (const std::exception& e) {
      std::cerr << "navgraph: " << e.what() << "\n";
      return kUsage;
    }
    for (const auto& e : plan.errors)
      std::cerr << "navgraph: " << args.replay_log << ": " << e << "\n";
    if (!plan.errors.empty()) return kInvalidGraph;
    if (plan.sources.empty()) {
      std::cerr << "navgraph: " << args.replay_log
                << ": no channel of the log belongs to a source node of " << args.graph_file
                << " (channels are matched by their navgraph.node metadata)\n";
      return kInvalidGraph;
    }
    if (!args.quiet) {
      for (const auto& k : plan.kept)
        std::cerr << "replay: node '" << k << "' has nothing in the log and runs as it is\n";
      for (const auto& u : plan.unused) std::cerr << "replay: log topic " << u << " is not used\n";
      for (const auto& n : plan.notes) std::cerr << "replay: " << n << "\n";
    }
    run.replace_sources = std::move(plan.sources);
  }

  // Recording: --record FILE, or the graph's record.file.
  std::unique_ptr<navgraph::log::Recorder> recorder;
  const std::string record_file = !args.record_file.empty() ? args.record_file : graph->record.file;
  if (!record_file.empty()) {
    const auto ports = RecordedPorts(*graph, args);
    if (!ports) return kUsage;
    navgraph::log::RecorderOptions rec;
    try {
      rec.writer.compression = navgraph::log::ParseCompression(
          !args.compression.empty() ? args.compression : graph->record.compression);
    } catch (const std::exception& e) {
      std::cerr << "navgraph: --compression: " << e.what() << "\n";
      return kUsage;
    }
    rec.writer.chunk_size = static_cast<uint64_t>(graph->record.chunk_size);
    rec.metadata = {{"graph", fs::path(args.graph_file).filename().string()},
                    {"navgraph_version", NAVGRAPH_VERSION}};
    if (!args.replay_log.empty())
      rec.metadata["replayed_from"] = fs::path(args.replay_log).filename().string();
    try {
      if (const auto parent = fs::path(record_file).parent_path(); !parent.empty())
        fs::create_directories(parent);
      recorder = std::make_unique<navgraph::log::Recorder>(record_file, *ports, rec);
    } catch (const std::exception& e) {
      std::cerr << "navgraph: " << e.what() << "\n";
      return kOutputFailed;
    }
    run.taps = recorder->Taps();
  }

  InstallStopHandlers();
  ng::Runtime runtime(*graph, run);
  std::jthread timer;
  if (args.stop_after_s > 0) {
    timer = std::jthread([&runtime, s = args.stop_after_s](std::stop_token stop) {
      const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(s);
      while (!stop.stop_requested() && std::chrono::steady_clock::now() < end)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      if (!stop.stop_requested()) runtime.RequestStop();
    });
  }
  const ng::RunReport report = runtime.Run();
  if (timer.joinable()) {
    timer.request_stop();
    timer.join();
  }
  RestoreDefaultSignals();

  for (const auto& e : report.errors) std::cerr << "navgraph: " << e.ToString() << "\n";
  if (!args.quiet) std::cerr << report.stats.ToTable();
  int code = report.ok ? (report.interrupted ? kInterrupted : kOk) : kRunFailed;
  if (recorder) {
    try {
      recorder->Close();
      const auto st = recorder->stats();
      if (!args.quiet)
        std::cerr << "recorded " << st.messages << " messages (" << st.payload_bytes / 1e6
                  << " MB) to " << record_file << "\n";
      if (st.forced > 0)
        std::cerr << "navgraph: warning: " << st.forced
                  << " messages were logged before every channel could be merged by time (a "
                     "silent channel held the merge back); the log order is not reproducible\n";
    } catch (const std::exception& e) {
      std::cerr << "navgraph: " << e.what() << "\n";
      if (code == kOk) code = kOutputFailed;
    }
  }
  if (args.profile) {
    try {
      const fs::path dir = fs::path(out) / "profile";
      fs::create_directories(dir);
      if (const auto failure = base::WriteFileAtomically(dir / "stats.json", report.stats.ToJson()))
        throw std::runtime_error((dir / "stats.json").string() + ": " + failure->message());
      runtime.WriteTrace(dir / "trace.json");
      if (!args.quiet)
        std::cerr << "profile: " << (dir / "stats.json").string() << ", "
                  << (dir / "trace.json").string() << " (open the trace in ui.perfetto.dev)\n";
    } catch (const std::exception& e) {
      std::cerr << "navgraph: " << e.what() << "\n";
      if (code == kOk) code = kOutputFailed;
    }
  }
  if (report.interrupted) std::cerr << "navgraph: stopped by signal; outputs flushed\n";
  return code;
}

// `navgraph info LOG`, in the manner of `mcap info`.
int Info(const std::string& file) {
  try {
    navgraph::log::McapReader reader(file);
    // Counts and times from one pass over the messages, not the Statistics record: it
    // may be missing (it is optional) or describe a file since cut off. Per channel, its
    // own span: sensors on different clocks share a log, and one global duration would
    // misstate their rates.
    struct ChannelTally {
      uint64_t count = 0, first = UINT64_MAX, last = 0;
    };
    std::map<uint16_t, ChannelTally> tally;
    uint64_t messages = 0, first_time = UINT64_MAX, last_time = 0;
    reader.ReadMessages({}, [&](const navgraph::log::MessageView& m) {
      ChannelTally& t = tally[m.channel->id];
      ++t.count;
      t.first = std::min(t.first, m.log_time);
      t.last = std::max(t.last, m.log_time);
      ++messages;
      first_time = std::min(first_time, m.log_time);
      last_time = std::max(last_time, m.log_time);
      return true;
    });
    if (messages == 0) first_time = last_time = 0;
    const double duration_s = static_cast<double>(last_time - first_time) * 1e-9;
    std::printf("file:     %s (%.1f MB)\n", file.c_str(),
                static_cast<double>(fs::file_size(file)) / 1e6);
    std::printf("library:  %s\n", reader.library().c_str());
    std::printf("profile:  %s\n", reader.profile().empty() ? "(none)" : reader.profile().c_str());
    std::printf("messages: %llu\n", static_cast<unsigned long long>(messages));
    std::printf("duration: %.3f s\n", duration_s);
    auto stamp = [](uint64_t ns) {
      char text[40];
      std::snprintf(text, sizeof text, "%llu.%09llu",
                    static_cast<unsigned long long>(ns / 1'000'000'000),
                    static_cast<unsigned long long>(ns % 1'000'000'000));
      return std::string(text);
    };
    std::printf("start:    %s\n", stamp(first_time).c_str());
    std::printf("end:      %s\n", stamp(last_time).c_str());
    std::printf("chunks:   %zu\n", reader.chunks().size());
    // Per compression: chunk count and sizes, as `mcap info` prints them.
    std::map<std::string, std::array<uint64_t, 3>> by_compression;  // chunks, compressed, raw
    for (const auto& c : reader.chunks()) {
      auto& agg = by_compression[c.compression.empty() ? "none" : c.compression];
      agg[0] += 1;
      agg[1] += c.compressed_size;
      agg[2] += c.uncompressed_size;
    }
    for (const auto& [name, agg] : by_compression) {
      std::printf("  %-5s %llu chunks, %.2f MB -> %.2f MB (%.1f%%)\n", name.c_str(),
                  static_cast<unsigned long long>(agg[0]), static_cast<double>(agg[2]) / 1e6,
                  static_cast<double>(agg[1]) / 1e6,
                  agg[2] ? 100.0 * static_cast<double>(agg[1]) / static_cast<double>(agg[2]) : 0.0);
    }
    std::printf("channels: %zu\n", reader.channels().size());
    size_t width = 5;
    for (const auto& [id, c] : reader.channels()) width = std::max(width, c.topic.size());
    for (const auto& [id, c] : reader.channels()) {
      const ChannelTally t = tally.count(id) ? tally.at(id) : ChannelTally{};
      const uint64_t count = t.count;
      const auto schema = reader.schemas().find(c.schema_id);
      const std::string schema_name =
          schema == reader.schemas().end() ? "(no schema)" : schema->second.name;
      const double seconds = count > 1 ? static_cast<double>(t.last - t.first) * 1e-9 : 0.0;
      std::printf("  (%u) %-*s %8llu msgs (%8.2f Hz)  : %s [%s]\n", id, static_cast<int>(width),
                  c.topic.c_str(), static_cast<unsigned long long>(count),
                  seconds > 0 && count > 1 ? static_cast<double>(count - 1) / seconds : 0.0,
                  schema_name.c_str(), c.message_encoding.c_str());
    }
    std::printf("complete: %s\n", reader.complete() ? "yes (summary, footer and CRCs checked)"
                                                    : "no (read by scanning; see below)");
    for (const auto& issue : reader.issues())
      std::printf("  at byte %llu: %s\n", static_cast<unsigned long long>(issue.offset),
                  issue.what.c_str());
    return kOk;
  } catch (const std::exception& e) {
    std::cerr << "navgraph: " << e.what() << "\n";
    return kUsage;
  }
}

// ---- registration ----------------------------------------------------------------------

CommandAction SetupRun(CLI::App& run) {
  auto args = std::make_shared<RunArgs>();
  run.add_option("graph", args->graph_file, "Graph YAML file")->required();
  run.add_option("--set", args->sets, "Set a graph variable: NAME=VALUE (repeatable)");
  run.add_option("--out", args->out_dir, "Output directory, the ${out} variable (default: out)");
  run.add_option("--threads", args->threads, "Worker threads (default: all cores)")
      ->check(CLI::Range(0, 1024));
  run.add_flag("--profile", args->profile,
               "Per-node latency table, OUT/profile/stats.json and trace.json");
  run.add_flag("-q,--quiet", args->quiet, "No progress line and no summary table");
  run.add_option("--record", args->record_file,
                 "Record ports to this MCAP log (default ports: the graph's record.ports, else "
                 "every source node's outputs)");
  run.add_option("--record-port", args->record_ports, "Record this NODE.PORT (repeatable)");
  run.add_option("--compression", args->compression, "Log compression: zstd (default), lz4, none")
      ->check(CLI::IsMember({"none", "zstd", "lz4"}));
  run.add_option("--replay", args->replay_log,
                 "Replay this MCAP log: its source nodes become players of the recorded ports");
  auto* rate =
      run.add_option("--rate", args->rate, "Replay at K times the recorded rate (default 1)")
          ->check(CLI::PositiveNumber);
  auto* fast =
      run.add_flag("--fast", args->fast, "Replay as fast as possible (back-pressure, no drops)");
  fast->excludes(rate);
  run.add_option("--start", args->start_s, "Skip the first S seconds of the log")
      ->check(CLI::NonNegativeNumber);
  run.add_option("--duration", args->duration_s, "Replay S seconds of the log")
      ->check(CLI::NonNegativeNumber);
  run.add_flag("--loop", args->loop, "Replay the log again and again (stop with Ctrl-C)");
  return [args](const CommandContext& context) { return Run(*args, context); };
}

CommandAction SetupRecord(CLI::App& record) {
  auto args = std::make_shared<RunArgs>();
  args->sources_only = true;
  record.add_option("graph", args->graph_file, "Graph YAML file")->required();
  record.add_option("-o,--output", args->record_file, "MCAP log to write")->required();
  record.add_option("--set", args->sets, "Set a graph variable: NAME=VALUE (repeatable)");
  record.add_option("--compression", args->compression, "zstd (default), lz4, none")
      ->check(CLI::IsMember({"none", "zstd", "lz4"}));
  record
      .add_option("--duration", args->stop_after_s,
                  "Stop after S seconds of wall time (default: until the sources end or Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  record.add_flag("-q,--quiet", args->quiet, "No progress line and no summary table");
  return [args](const CommandContext& context) { return Run(*args, context); };
}

CommandAction SetupInfo(CLI::App& info) {
  auto file = std::make_shared<std::string>();
  info.add_option("log", *file, "MCAP file")->required();
  return [file](const CommandContext&) { return Info(*file); };
}

struct GraphFilesArgs {
  std::vector<std::string> files;
  std::vector<std::string> sets;
};

CommandAction SetupValidate(CLI::App& validate) {
  auto args = std::make_shared<GraphFilesArgs>();
  validate.add_option("graphs", args->files, "Graph YAML files")->required();
  validate.add_option("--set", args->sets, "Set a graph variable: NAME=VALUE (repeatable)");
  return [args](const CommandContext& context) {
    const auto options = MakeLoadOptions(args->sets, "out");
    if (!options) return int{kUsage};
    bool all_ok = true;
    for (const auto& f : args->files) {
      if (Load(f, context.nodes, *options)) {
        std::cout << f << ": ok\n";
      } else {
        all_ok = false;
      }
    }
    return int{all_ok ? kOk : kInvalidGraph};
  };
}

int DescribeNodes(const ng::Registry& registry, const std::string& kind, bool markdown) {
  if (markdown) {
    std::cout << ng::NodeReferenceMarkdown(registry);
    return kOk;
  }
  if (!kind.empty()) {
    if (const ng::NodeType* t = registry.Find(kind)) {
      std::cout << ng::DescribeNodeType(*t);
      return kOk;
    }
    std::vector<std::string> kinds;
    for (const auto* t : registry.All()) kinds.push_back(t->kind);
    std::cerr << "navgraph: unknown node type '" << kind << "'";
    auto close = ng::ClosestMatches(kind, kinds);
    if (!close.empty()) std::cerr << " (did you mean '" << close.front() << "'?)";
    std::cerr << "\n";
    return kUsage;
  }
  for (const auto* t : registry.All())
    std::printf("%-28s %s\n", t->kind.c_str(), t->summary.c_str());
  return kOk;
}

CommandAction SetupNodes(CLI::App& nodes) {
  struct Args {
    std::string kind;
    bool markdown = false;
  };
  auto args = std::make_shared<Args>();
  nodes.add_option("kind", args->kind, "Node type to describe");
  nodes.add_flag("--markdown", args->markdown, "Print the node reference (docs/nodes.md)");
  return [args](const CommandContext& context) {
    return DescribeNodes(context.nodes, args->kind, args->markdown);
  };
}

CommandAction SetupGraph(CLI::App& draw) {
  struct Args {
    std::string file;
    std::string format = "dot";
    std::vector<std::string> sets;
  };
  auto args = std::make_shared<Args>();
  draw.add_option("graph", args->file, "Graph YAML file")->required();
  draw.add_option("--format", args->format, "dot or mermaid")
      ->check(CLI::IsMember({"dot", "mermaid"}));
  draw.add_option("--set", args->sets, "Set a graph variable: NAME=VALUE (repeatable)");
  return [args](const CommandContext& context) {
    const auto options = MakeLoadOptions(args->sets, "out");
    if (!options) return int{kUsage};
    auto graph = Load(args->file, context.nodes, *options);
    if (!graph) return int{kInvalidGraph};
    std::cout << (args->format == "dot" ? ng::GraphToDot(*graph) : ng::GraphToMermaid(*graph));
    return int{kOk};
  };
}

}  // namespace

void RegisterEngineCommands(CommandRegistry& commands) {
  commands.Add({"run", "Validate and run a graph, live or on a log", SetupRun});
  commands.Add({"record", "Run a graph's source nodes (the sensors) alone and record them to MCAP",
                SetupRecord});
  commands.Add({"info", "Describe an MCAP log: topics, counts, rates, duration", SetupInfo});
  commands.Add(
      {"validate", "Check graphs without running them; prints every error", SetupValidate});
  commands.Add({"nodes", "List node types, or describe one (ports, parameters)", SetupNodes});
  commands.Add({"graph", "Draw a graph as DOT or Mermaid, port types on the edges", SetupGraph});
}

}  // namespace navgraph::cli
