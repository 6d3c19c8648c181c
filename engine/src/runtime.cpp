// The runtime: one tbb::flow::function_node per graph node runs it; the engine keeps
// each node's input queue itself so that it can bound queues per edge, drop the
// oldest message of a drop_oldest edge, restore sequence order after a parallel node
// and hold sources back (back-pressure) while any queue downstream is full.
//
// Message path: a source thread (one std::jthread per source) emits -> admission
// (replay: wait for room; live: keep the newest frames, drop the oldest) -> Push onto
// every edge of the port (the target's queue) -> try_put a trigger to the target's
// function_node -> its body pops one item, joins, calls Process, and forwards the
// emissions (in pop order for parallel nodes).

#include "navgraph/engine/runtime.hpp"

#include <oneapi/tbb/flow_graph.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/task_arena.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "joiner.hpp"
#include "navgraph/base/atomic_file.hpp"

namespace navgraph::engine {

std::string NodeError::ToString() const {
  std::string s = "node '" + node + "' (" + kind + ") failed in " + phase;
  if (stamp_ns >= 0) s += " at stamp " + std::to_string(stamp_ns) + " ns";
  return s + ": " + what;
}

namespace {

using internal::JoinedSet;
using internal::JoinItem;
using internal::Origin;

int64_t WallNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

int ThreadId() { return static_cast<int>(::syscall(SYS_gettid)); }

// The message of the exception being handled; call only inside a catch block. Nodes
// may throw anything: a std::exception gives its what(), anything else a placeholder.
std::string CurrentExceptionMessage() {
  try {
    throw;
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "unknown exception";
  }
}

void StoreMin(std::atomic<int64_t>& a, int64_t v) {
  int64_t cur = a.load();
  while (v < cur && !a.compare_exchange_weak(cur, v)) {
  }
}

void StoreMax(std::atomic<int64_t>& a, int64_t v) {
  int64_t cur = a.load();
  while (v > cur && !a.compare_exchange_weak(cur, v)) {
  }
}

struct NodeRt;

struct EdgeRt {
  const EdgeSpec* spec = nullptr;
  NodeRt* target = nullptr;
  int port = 0;
  int capacity = 1;
  QueuePolicy policy = QueuePolicy::kBlock;
  // Messages of this edge the target has not finished with: queued, being processed,
  // waiting in its reorder buffer, or held by its join. Guarded by target queue_mu.
  int pending = 0;
  std::vector<NodeRt*> live_sources;  // live sources upstream, retried when room frees
};

struct QueueItem {
  TypedMessage message;
  int port = 0;
  EdgeRt* edge = nullptr;
  Origin origin;
};

struct Emission {
  int port = 0;
  TypedMessage message;
  Origin origin;
  uint64_t hop_flow_base = 0;  // profiling: trace flow ids base, base + 1, ... per edge
};

struct TraceEvent {
  char phase;  // 'X' slice, 'C' queue depth, 'D' drop count, 's'/'t'/'f' flow
  int node;    // index into nodes_, -1 for none
  int tid;
  int64_t ts_ns;
  int64_t dur_ns;  // 'X' only
  uint64_t id;     // flow id, or the counter value
  uint64_t seq;
  int64_t stamp_ns;
};

struct NodeRt {
  const NodeSpec* spec = nullptr;
  int index = 0;
  std::unique_ptr<Node> node;
  std::unique_ptr<SourceNode> source;
  std::vector<std::vector<EdgeRt*>> outputs;  // per output port
  bool is_sink = false;
  bool reorder = false;  // parallel: restore pop order before forwarding
  bool live = false;     // a source in live mode
  std::function<std::unique_ptr<SourceNode>()> replacement;  // replaces make_source
  std::vector<std::vector<const PortTap*>> taps;             // per output port

  // Input queue.
  std::mutex queue_mu;
  std::deque<QueueItem> queue;
  size_t depth_max = 0;
  uint64_t next_pop = 0;
  std::unique_ptr<tbb::flow::function_node<int, tbb::flow::continue_msg, tbb::flow::queueing>>
      runner;

  // Join state.
  std::mutex join_mu;
  internal::Joiner joiner;
  std::vector<NodeRt*> primary_sources;  // sources upstream of input 0
  std::string join_blocked_on;
  bool join_released_on_stall = false;

  // Reordering of a parallel node's output.
  std::mutex reorder_mu;
  uint64_t next_forward = 0;
  struct Finished {
    std::vector<Emission> emissions;
    EdgeRt* edge;  // released once the emissions are forwarded
  };
  std::map<uint64_t, Finished> finished;

  // Source state.
  std::vector<EdgeRt*> watched_edges;        // block edges reachable downstream
  std::atomic<bool> source_finished{false};  // its Poll loop is over
  std::mutex live_mu;
  std::deque<Emission> live_pending;
  size_t live_capacity = 1;

  // Statistics.
  std::atomic<uint64_t> calls{0}, emitted{0}, errors{0}, drops{0};
  std::mutex stats_mu;
  std::vector<double> latency_us, end_to_end_us;
};

}  // namespace

class Runtime::Impl {
 public:
  Impl(const GraphSpec& graph, RunOptions options) : graph_(graph), options_(std::move(options)) {
    threads_ = options_.threads > 0 ? options_.threads : tbb::info::default_concurrency();
    std::map<std::string, NodeRt*> by_name;
    for (const auto& spec : graph_.nodes) {
      auto n = std::make_unique<NodeRt>();
      n->spec = &spec;
      n->index = static_cast<int>(nodes_.size());
      n->outputs.resize(spec.type->outputs.size());
      n->taps.resize(spec.type->outputs.size());
      n->reorder = spec.concurrency == Concurrency::kParallel;
      n->live = spec.type->is_source() && spec.type->source_mode == SourceMode::kLive;
      by_name[spec.name] = n.get();
      nodes_.push_back(std::move(n));
    }
    for (const auto& [name, make] : options_.replace_sources) {
      auto it = by_name.find(name);
      if (it == by_name.end() || !it->second->spec->type->is_source())
        throw std::invalid_argument("cannot replace '" + name +
                                    "': the graph has no source node of that name");
      it->second->replacement = make;
      it->second->live = false;
    }
    for (const auto& tap : options_.taps) {
      auto it = by_name.find(tap.node);
      if (it == by_name.end())
        throw std::invalid_argument("cannot tap '" + tap.node + "." + tap.port + "': no node '" +
                                    tap.node + "'");
      const int port = it->second->spec->type->OutputIndex(tap.port);
      if (port < 0)
        throw std::invalid_argument("cannot tap '" + tap.node + "." + tap.port + "': " +
                                    it->second->spec->kind + " has no output '" + tap.port + "'");
      it->second->taps[port].push_back(&tap);
    }
    for (const auto& e : graph_.edges) {
      auto edge = std::make_unique<EdgeRt>();
      edge->spec = &e;
      NodeRt* from = by_name.at(e.from_node);
      edge->target = by_name.at(e.to_node);
      edge->port = edge->target->spec->type->InputIndex(e.to_port);
      edge->capacity = std::max(1, e.queue);
      edge->policy = e.policy;
      from->outputs[from->spec->type->OutputIndex(e.from_port)].push_back(edge.get());
      edges_.push_back(std::move(edge));
    }
    for (auto& n : nodes_) {
      n->is_sink = std::all_of(n->outputs.begin(), n->outputs.end(),
                               [](const auto& v) { return v.empty(); });
      const auto& inputs = n->spec->type->inputs;
      if (!n->spec->type->is_source() && n->spec->join.policy != JoinPolicy::kNone) {
        std::vector<bool> connected(inputs.size(), false);
        for (const auto& e : edges_) {
          if (e->target == n.get()) connected[e->port] = true;
        }
        n->joiner = internal::Joiner(n->spec->join, connected);
        // The sources whose messages can reach input 0 (reverse reachability).
        std::set<NodeRt*> seen;
        std::vector<NodeRt*> stack;
        for (const auto& e : edges_) {
          if (e->target == n.get() && e->port == 0) stack.push_back(by_name.at(e->spec->from_node));
        }
        while (!stack.empty()) {
          NodeRt* cur = stack.back();
          stack.pop_back();
          if (!seen.insert(cur).second) continue;
          if (cur->spec->type->is_source()) n->primary_sources.push_back(cur);
          for (const auto& e : edges_) {
            if (e->target == cur) stack.push_back(by_name.at(e->spec->from_node));
          }
        }
      }
    }
    // Each source watches the block edges it can reach: it is admitted only while all
    // of them have room (back-pressure). Live sources are retried when room frees.
    for (auto& n : nodes_) {
      if (!n->spec->type->is_source()) continue;
      std::set<NodeRt*> seen;
      std::vector<NodeRt*> stack{n.get()};
      std::set<EdgeRt*> watched;
      while (!stack.empty()) {
        NodeRt* cur = stack.back();
        stack.pop_back();
        for (const auto& port : cur->outputs) {
          for (EdgeRt* e : port) {
            watched.insert(e);
            if (seen.insert(e->target).second) stack.push_back(e->target);
          }
        }
      }
      const bool live = n->live;
      size_t capacity = 1;
      for (EdgeRt* e : watched) {
        if (e->policy == QueuePolicy::kBlock) n->watched_edges.push_back(e);
        if (live) e->live_sources.push_back(n.get());
      }
      for (const auto& port : n->outputs) {
        for (EdgeRt* e : port) capacity = std::max(capacity, static_cast<size_t>(e->capacity));
      }
      n->live_capacity = capacity;
    }
    topo_order_ = TopologicalOrder();
  }

  // The function_nodes unregister from their graph when destroyed, so they must go
  // before it (members would destroy the graph first: it is declared after nodes_).
  ~Impl() {
    if (graph_tbb_) Drain();
    for (auto& n : nodes_) n->runner.reset();
    graph_tbb_.reset();
    arena_.reset();
  }

  RunReport Run();
  void RequestStop() { stop_.request_stop(); }
  void WriteTrace(const std::filesystem::path& file) const;

  // ---- called from node bodies and source threads --------------------------------

  // A source's taps see its messages as emitted (SourceEmitter), everyone else's here.
  void Forward(NodeRt& from, std::vector<Emission>& emissions) {
    for (auto& em : emissions) {
      if (!from.source) Tap(from, em.port, em.message);
      from.emitted.fetch_add(1, std::memory_order_relaxed);
      const auto& edges = from.outputs[em.port];
      for (size_t i = 0; i < edges.size(); ++i)
        Push(*edges[i], em, em.hop_flow_base ? em.hop_flow_base + i : 0);
    }
  }

  void Tap(NodeRt& from, int port, const TypedMessage& message) {
    for (const PortTap* tap : from.taps[port]) {
      try {
        tap->on_message(message);
      } catch (...) {
        Fail(from, "record", message.message->header.stamp_ns,
             "tap on port '" + tap->port + "': " + CurrentExceptionMessage(), true);
      }
    }
  }

  // Profiling: one trace flow per edge an emission travels, started now on this thread
  // (inside the emitting node's slice); each consumer's slice ends its flow. Returns
  // the first id.
  uint64_t StartHopFlows(const NodeRt& from, int port) {
    const size_t edges = from.outputs[port].size();
    if (!options_.profile || edges == 0) return 0;
    const uint64_t base = next_flow_.fetch_add(edges);
    const int tid = ThreadId();
    const int64_t now = WallNs();
    for (size_t i = 0; i < edges; ++i) Trace({'s', from.index, tid, now, 0, base + i, 0, 0});
    return base;
  }

 private:
  class BodyContext;
  class SourceEmitter;
  class CloseEmitter;

  void Push(EdgeRt& edge, const Emission& em, uint64_t hop_flow) {
    NodeRt& t = *edge.target;
    size_t depth;
    uint64_t drops = 0;  // the node's drop count after a drop, 0 if none
    {
      std::lock_guard lock(t.queue_mu);
      if (edge.policy == QueuePolicy::kDropOldest && edge.pending >= edge.capacity) {
        auto it = std::find_if(t.queue.begin(), t.queue.end(),
                               [&](const QueueItem& q) { return q.edge == &edge; });
        if (it != t.queue.end()) {
          t.queue.erase(it);
          --edge.pending;
          in_flight_.fetch_sub(1);
          drops = t.drops.fetch_add(1, std::memory_order_relaxed) + 1;
        }
      }
      t.queue.push_back(QueueItem{em.message, edge.port, &edge, em.origin});
      t.queue.back().origin.hop_flow = hop_flow;
      ++edge.pending;
      in_flight_.fetch_add(1);
      progress_.fetch_add(1, std::memory_order_relaxed);
      depth = t.queue.size();
      t.depth_max = std::max(t.depth_max, depth);
    }
    if (options_.profile) {
      const int64_t now = WallNs();
      Trace({'C', t.index, ThreadId(), now, 0, depth, 0, 0});
      if (drops > 0) Trace({'D', t.index, ThreadId(), now, 0, drops, 0, 0});
    }
    t.runner->try_put(0);
  }

  bool Admissible(const NodeRt& source) {
    for (EdgeRt* e : source.watched_edges) {
      std::lock_guard lock(e->target->queue_mu);
      if (e->pending >= e->capacity) return false;
    }
    return true;
  }

  // The target is done with one message of `edge`: its place is free again.
  void Release(EdgeRt& edge) {
    bool was_full;
    {
      std::lock_guard lock(edge.target->queue_mu);
      was_full = edge.pending >= edge.capacity;
      --edge.pending;
      progress_.fetch_add(1, std::memory_order_relaxed);
    }
    if (was_full) {
      // Taking the admission lock orders this with a waiting source's check, so the
      // wake-up is not lost between its check and its wait.
      { std::lock_guard lock(admit_mu_); }
      admit_cv_.notify_all();
      for (NodeRt* s : edge.live_sources) AdmitLive(*s);
    }
  }
  void Release(const std::vector<void*>& edges) {
    for (void* e : edges) Release(*static_cast<EdgeRt*>(e));
  }

  // A source has waited for room while nothing was queued or running and nothing moved:
  // only joins hold messages. A join whose primary stream has ended stops holding for
  // good (nothing else would ever let its secondaries go); if there is none and every
  // replay source waits, joins wait on each other and all let their held messages go
  // once. Returns whether anything was let go.
  bool ResolveStall();

  void AdmitLive(NodeRt& source) {
    std::lock_guard lock(source.live_mu);
    while (!source.live_pending.empty() && Admissible(source)) {
      std::vector<Emission> one{std::move(source.live_pending.front())};
      source.live_pending.pop_front();
      Forward(source, one);
    }
  }

  void Body(NodeRt& n);
  void CloseNode(NodeRt& n);
  void EndTaps(NodeRt& n);
  void ProcessSet(NodeRt& n, JoinedSet& set, int port, std::vector<Emission>& out);
  void SourceLoop(NodeRt& n);
  void Fail(NodeRt& n, const char* phase, int64_t stamp, const std::string& what, bool stop) {
    {
      std::lock_guard lock(errors_mu_);
      errors_.push_back(NodeError{n.spec->name, n.spec->kind, stamp, phase, what});
      if (stop) failed_ = true;
    }
    if (stop) RequestStop();
  }
  void Trace(const TraceEvent& e) {
    std::lock_guard lock(trace_mu_);
    if (trace_.size() < options_.max_trace_events) trace_.push_back(e);
  }
  std::vector<NodeRt*> TopologicalOrder();
  void Drain() {
    arena_->execute([&] { graph_tbb_->wait_for_all(); });
  }
  void PrintProgress(bool final);
  RunStats CollectStats(double wall_s);

  const GraphSpec& graph_;
  RunOptions options_;
  int threads_ = 1;
  std::vector<std::unique_ptr<NodeRt>> nodes_;
  std::vector<std::unique_ptr<EdgeRt>> edges_;
  std::vector<NodeRt*> topo_order_;
  std::unique_ptr<tbb::task_arena> arena_;
  std::unique_ptr<tbb::flow::graph> graph_tbb_;
  std::stop_source stop_;
  std::mutex admit_mu_;
  std::condition_variable admit_cv_;
  std::atomic<uint64_t> next_flow_{1};
  std::atomic<int64_t> in_flight_{0};    // messages queued or being processed
  std::atomic<int> waiting_sources_{0};  // replay sources waiting for room
  std::atomic<uint64_t> progress_{0};    // bumped by every push and release
  std::atomic<uint64_t> source_messages_{0};
  std::atomic<int64_t> first_stamp_{INT64_MAX}, last_stamp_{INT64_MIN};
  std::mutex done_mu_;
  std::condition_variable done_cv_;
  std::atomic<int> sources_running_{0};
  std::mutex errors_mu_;
  std::vector<NodeError> errors_;
  bool failed_ = false;
  mutable std::mutex trace_mu_;
  std::vector<TraceEvent> trace_;
  std::map<int, std::string> thread_names_;
  int64_t start_ns_ = 0;
  int64_t last_progress_ns_ = 0;
};

// The context a node's Process sees; collects emissions so that a call that throws
// emits nothing and a parallel node's output can be reordered.
class Runtime::Impl::BodyContext : public ProcessContext {
 public:
  BodyContext(Impl& impl, NodeRt& n, JoinedSet& set, int port, std::vector<Emission>& out)
      : impl_(impl), n_(n), out_(out), origin_(set.origin) {
    node_name_ = &n.spec->name;
    port_ = port;
    inputs_ = std::move(set.inputs);
  }
  void EmitTyped(int port, TypedMessage message) override {
    CheckOutput(*n_.spec, port, message);
    out_.push_back(Emission{port, std::move(message), origin_, impl_.StartHopFlows(n_, port)});
  }
  static void CheckOutput(const NodeSpec& spec, int port, const TypedMessage& m) {
    const auto& outs = spec.type->outputs;
    if (port < 0 || port >= static_cast<int>(outs.size())) {
      throw std::logic_error("emit on output " + std::to_string(port) + ", but " + spec.kind +
                             " has " + std::to_string(outs.size()) + " outputs");
    }
    if (!m.message) throw std::logic_error("emit of a null message on '" + outs[port].name + "'");
    if (m.type != outs[port].type) {
      throw std::logic_error("emit of " + std::string(m.type->name) + " on output '" +
                             outs[port].name + "' declared " + std::string(outs[port].type->name));
    }
  }

 private:
  Impl& impl_;
  NodeRt& n_;
  std::vector<Emission>& out_;
  Origin origin_;
};

class Runtime::Impl::SourceEmitter : public Emitter {
 public:
  SourceEmitter(Impl& impl, NodeRt& n) : impl_(impl), n_(n) {}
  void EmitTyped(int port, TypedMessage message) override {
    BodyContext::CheckOutput(*n_.spec, port, message);
    impl_.Tap(n_, port, message);
    const int64_t stamp = message.message->header.stamp_ns;
    const uint64_t seq = message.message->header.seq;
    Emission em{port, std::move(message), Origin{impl_.next_flow_.fetch_add(1), WallNs()}};
    // Profiling: the emission (admission wait included) is the source's slice, and the
    // flows of its edges start inside it.
    const int64_t t0 = em.origin.emit_wall_ns;
    em.hop_flow_base = impl_.StartHopFlows(n_, port);
    struct SliceOnExit {
      Impl& impl;
      const NodeRt& n;
      int64_t t0;
      uint64_t flow, seq;
      int64_t stamp;
      ~SliceOnExit() {
        if (impl.options_.profile)
          impl.Trace({'X', n.index, ThreadId(), t0, WallNs() - t0, flow, seq, stamp});
      }
    } slice{impl_, n_, t0, em.origin.flow_id, seq, stamp};
    impl_.source_messages_.fetch_add(1, std::memory_order_relaxed);
    StoreMin(impl_.first_stamp_, stamp);
    StoreMax(impl_.last_stamp_, stamp);
    if (n_.live) {
      uint64_t drops = 0;
      {
        std::lock_guard lock(n_.live_mu);
        n_.live_pending.push_back(std::move(em));
        while (n_.live_pending.size() > n_.live_capacity) {
          n_.live_pending.pop_front();
          drops = n_.drops.fetch_add(1, std::memory_order_relaxed) + 1;
        }
      }
      if (drops > 0 && impl_.options_.profile)
        impl_.Trace({'D', n_.index, ThreadId(), WallNs(), 0, drops, 0, 0});
      impl_.AdmitLive(n_);
      return;
    }
    // Replay: wait for room downstream. On a stop the message is still admitted so
    // that nothing produced is lost; the graph drains it.
    std::unique_lock lock(impl_.admit_mu_);
    if (!impl_.Admissible(n_)) {
      impl_.waiting_sources_.fetch_add(1);
      // Stalled: nothing queued or running and nothing moved for 100 ms of wall time.
      uint64_t seen_progress = impl_.progress_.load();
      auto quiet_since = std::chrono::steady_clock::now();
      while (!impl_.stop_.stop_requested() && !impl_.Admissible(n_)) {
        impl_.admit_cv_.wait_for(lock, std::chrono::milliseconds(20));
        const uint64_t progress = impl_.progress_.load();
        const auto now = std::chrono::steady_clock::now();
        if (progress != seen_progress || impl_.in_flight_.load() != 0) {
          seen_progress = progress;
          quiet_since = now;
        } else if (now - quiet_since >= std::chrono::milliseconds(100) && !impl_.Admissible(n_)) {
          lock.unlock();
          impl_.ResolveStall();
          lock.lock();
          quiet_since = std::chrono::steady_clock::now();
        }
      }
      impl_.waiting_sources_.fetch_sub(1);
    }
    lock.unlock();
    std::vector<Emission> one{std::move(em)};
    impl_.Forward(n_, one);
  }

 private:
  Impl& impl_;
  NodeRt& n_;
};

class Runtime::Impl::CloseEmitter : public Emitter {
 public:
  CloseEmitter(Impl& impl, NodeRt& n) : impl_(impl), n_(n) {}
  void EmitTyped(int port, TypedMessage message) override {
    BodyContext::CheckOutput(*n_.spec, port, message);
    std::vector<Emission> one{
        Emission{port, std::move(message), Origin{impl_.next_flow_.fetch_add(1), WallNs()}}};
    impl_.Forward(n_, one);
  }

 private:
  Impl& impl_;
  NodeRt& n_;
};

void Runtime::Impl::CloseNode(NodeRt& n) {
  try {
    if (n.source) {
      n.source->Close();
    } else {
      CloseEmitter out(*this, n);
      n.node->Close(out);
    }
  } catch (...) {
    Fail(n, "close", -1, CurrentExceptionMessage(), true);
  }
  Drain();
  if (!n.source) EndTaps(n);  // a source's taps ended with its Poll loop
}

void Runtime::Impl::EndTaps(NodeRt& n) {
  for (const auto& port : n.taps) {
    for (const PortTap* tap : port) {
      if (!tap->on_end) continue;
      try {
        tap->on_end();
      } catch (...) {
        Fail(n, "record", -1, "tap on port '" + tap->port + "': " + CurrentExceptionMessage(),
             true);
      }
    }
  }
}

void Runtime::Impl::ProcessSet(NodeRt& n, JoinedSet& set, int port, std::vector<Emission>& out) {
  const msgs::Header& header = set.inputs[port].message->header;
  const int64_t stamp = header.stamp_ns;
  const uint64_t seq = header.seq;
  const uint64_t flow = set.origin.flow_id;
  const uint64_t hop_flow = set.origin.hop_flow;
  const int64_t emit_ns = set.origin.emit_wall_ns;
  const size_t before = out.size();
  BodyContext ctx(*this, n, set, port, out);
  const int64_t t0 = options_.profile ? WallNs() : 0;  // the clock only when profiling
  try {
    n.node->Process(ctx);
  } catch (...) {
    out.resize(before);  // a failed call emits nothing
    n.errors.fetch_add(1, std::memory_order_relaxed);
    Fail(n, "process", stamp, CurrentExceptionMessage(), n.spec->on_error == OnError::kStop);
  }
  n.calls.fetch_add(1, std::memory_order_relaxed);
  if (options_.profile) {
    const int64_t t1 = WallNs();
    const int tid = ThreadId();
    {
      std::lock_guard lock(n.stats_mu);
      n.latency_us.push_back((t1 - t0) * 1e-3);
      if (n.is_sink) n.end_to_end_us.push_back((t1 - emit_ns) * 1e-3);
    }
    Trace({'X', n.index, tid, t0, t1 - t0, flow, seq, stamp});
    if (hop_flow) Trace({'f', n.index, tid, t0 + (t1 - t0) / 2, 0, hop_flow, seq, stamp});
  }
}

void Runtime::Impl::Body(NodeRt& n) {
  QueueItem item;
  uint64_t order = 0;
  size_t depth = 0;
  {
    std::lock_guard lock(n.queue_mu);
    if (n.queue.empty()) return;  // its message was dropped from a drop_oldest edge
    item = std::move(n.queue.front());
    n.queue.pop_front();
    order = n.next_pop++;
    depth = n.queue.size();
  }
  if (options_.profile) Trace({'C', n.index, ThreadId(), WallNs(), 0, depth, 0, 0});
  EdgeRt& edge = *item.edge;
  std::vector<Emission> out;
  if (n.spec->join.policy == JoinPolicy::kNone) {
    JoinedSet set{std::vector<TypedMessage>(n.spec->type->inputs.size()), item.origin};
    set.inputs[item.port] = std::move(item.message);
    ProcessSet(n, set, item.port, out);
  } else {
    // Joined nodes are serial (the loader enforces it): sets form in pop order. A
    // message of a block edge keeps its place while the join holds it.
    void* tag = edge.policy == QueuePolicy::kBlock ? &edge : nullptr;
    if (!tag) Release(edge);
    std::vector<JoinedSet> sets;
    std::vector<void*> released;
    {
      std::lock_guard lock(n.join_mu);
      n.joiner.Push(item.port, JoinItem{std::move(item.message), item.origin, tag}, sets, released);
    }
    for (auto& set : sets) ProcessSet(n, set, 0, out);
    Forward(n, out);
    Release(released);
    in_flight_.fetch_sub(1);
    return;
  }
  if (!n.reorder) {
    Forward(n, out);
    Release(edge);
    in_flight_.fetch_sub(1);
    return;
  }
  // Parallel: hand outputs on in pop order. A message keeps its place in its edge until
  // its outputs are forwarded, so a slow call holds the source back instead of letting
  // the reorder buffer grow.
  {
    std::lock_guard lock(n.reorder_mu);
    n.finished.emplace(order, NodeRt::Finished{std::move(out), &edge});
    while (!n.finished.empty() && n.finished.begin()->first == n.next_forward) {
      auto& done = n.finished.begin()->second;
      Forward(n, done.emissions);
      Release(*done.edge);
      n.finished.erase(n.finished.begin());
      ++n.next_forward;
    }
  }
  in_flight_.fetch_sub(1);
}

bool Runtime::Impl::ResolveStall() {
  auto release_joins = [&](bool only_ended, bool stop) {
    bool released_any = false;
    for (auto& n : nodes_) {
      if (n->source || n->spec->join.policy == JoinPolicy::kNone) continue;
      const bool ended = std::all_of(n->primary_sources.begin(), n->primary_sources.end(),
                                     [](const NodeRt* s) { return s->source_finished.load(); });
      if (only_ended && !ended) continue;
      std::vector<void*> released;
      {
        std::lock_guard lock(n->join_mu);
        if (!n->joiner.holding()) continue;
        if (stop) {
          n->joiner.StopHolding(released);
          n->join_released_on_stall = true;
        } else {
          n->joiner.ReleaseHeld(released);
        }
      }
      released_any = released_any || !released.empty();
      Release(released);
    }
    return released_any;
  };
  if (release_joins(/*only_ended=*/true, /*stop=*/true)) return true;
  if (waiting_sources_.load() == sources_running_.load()) {
    return release_joins(/*only_ended=*/false, /*stop=*/false);
  }
  return false;
}

void Runtime::Impl::SourceLoop(NodeRt& n) {
  {
    std::lock_guard lock(trace_mu_);
    thread_names_[ThreadId()] = "source " + n.spec->name;
  }
  SourceEmitter emitter(*this, n);
  const std::stop_token token = stop_.get_token();
  // Under on_error: skip a source that fails this many polls in a row is given up.
  constexpr int kMaxConsecutiveFailures = 100;
  int failures = 0;
  while (!token.stop_requested()) {
    PollResult r = PollResult::kMore;
    try {
      r = n.source->Poll(emitter, token);
      failures = 0;
    } catch (...) {
      n.errors.fetch_add(1, std::memory_order_relaxed);
      Fail(n, "poll", -1, CurrentExceptionMessage(), n.spec->on_error == OnError::kStop);
      ++failures;
    }
    if (failures == kMaxConsecutiveFailures) {
      // The input is lost from here on: that is a failed run, not a skipped message.
      Fail(n, "poll", -1, "gave up after " + std::to_string(failures) + " consecutive failures",
           true);
      break;
    }
    n.calls.fetch_add(1, std::memory_order_relaxed);
    if (r == PollResult::kEnd) break;
  }
  try {
    n.source->Flush(emitter);
  } catch (...) {
    n.errors.fetch_add(1, std::memory_order_relaxed);
    Fail(n, "flush", -1, CurrentExceptionMessage(), n.spec->on_error == OnError::kStop);
  }
  n.source_finished = true;
  // A source sends nothing after its loop: a recorder need not wait for it.
  EndTaps(n);
  {
    std::lock_guard lock(done_mu_);
    --sources_running_;
  }
  done_cv_.notify_all();
}

std::vector<NodeRt*> Runtime::Impl::TopologicalOrder() {
  std::map<NodeRt*, int> indegree;
  for (auto& n : nodes_) indegree[n.get()] = 0;
  for (auto& e : edges_) ++indegree[e->target];
  std::vector<NodeRt*> order, ready;
  for (auto& n : nodes_) {
    if (indegree[n.get()] == 0) ready.push_back(n.get());
  }
  std::reverse(ready.begin(), ready.end());
  while (!ready.empty()) {
    NodeRt* n = ready.back();
    ready.pop_back();
    order.push_back(n);
    for (const auto& port : n->outputs) {
      for (EdgeRt* e : port) {
        if (--indegree[e->target] == 0) ready.push_back(e->target);
      }
    }
  }
  return order;  // the loader rejected cycles, so every node is here
}

void Runtime::Impl::PrintProgress(bool final) {
  const int64_t now = WallNs();
  if (!final && now - last_progress_ns_ < 500'000'000) return;
  last_progress_ns_ = now;
  const double wall = (now - start_ns_) * 1e-9;
  const uint64_t frames = source_messages_.load();
  const int64_t first = first_stamp_.load(), last = last_stamp_.load();
  const double sensor = last > first ? (last - first) * 1e-9 : 0.0;
  uint64_t drops = 0;
  for (auto& n : nodes_) drops += n->drops.load();
  std::fprintf(
      stderr,
      "\r[navgraph] %llu messages  %.1f msg/s  %.1f s sensor time  RTF %.2fx  drops %llu   %s",
      static_cast<unsigned long long>(frames), wall > 0 ? frames / wall : 0.0, sensor,
      wall > 0 ? sensor / wall : 0.0, static_cast<unsigned long long>(drops), final ? "\n" : "");
  std::fflush(stderr);
}

RunReport Runtime::Impl::Run() {
  RunReport report;
  start_ns_ = WallNs();
  // TBB caps workers at the core count minus one for the main thread, which here only
  // watches; lift the cap for this run so that `threads` workers process.
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism,
                                  static_cast<size_t>(threads_) + 1);
  arena_ = std::make_unique<tbb::task_arena>(threads_, 0);
  arena_->execute([&] {
    graph_tbb_ = std::make_unique<tbb::flow::graph>();
    for (auto& n : nodes_) {
      if (n->spec->type->is_source()) continue;
      NodeRt* raw = n.get();
      const size_t concurrency =
          n->spec->concurrency == Concurrency::kParallel ? static_cast<size_t>(threads_) : 1;
      n->runner = std::make_unique<
          tbb::flow::function_node<int, tbb::flow::continue_msg, tbb::flow::queueing>>(
          *graph_tbb_, concurrency, [this, raw](int) {
            Body(*raw);
            return tbb::flow::continue_msg();
          });
    }
  });

  // Open: instantiate and open every node; a failure refuses to start.
  bool open_ok = true;
  for (NodeRt* n : topo_order_) {
    try {
      if (n->spec->type->is_source()) {
        n->source = n->replacement ? n->replacement() : n->spec->type->make_source(n->spec->params);
        n->source->Open();
      } else {
        n->node = n->spec->type->make_node(n->spec->params);
        n->node->Open();
      }
    } catch (...) {
      Fail(*n, "open", -1, CurrentExceptionMessage(), true);
      open_ok = false;
      break;
    }
  }

  if (open_ok) {
    std::vector<std::jthread> sources;
    for (NodeRt* n : topo_order_) {
      if (!n->source) continue;
      {
        std::lock_guard lock(done_mu_);
        ++sources_running_;
      }
      sources.emplace_back([this, n] { SourceLoop(*n); });
    }
    // Watch for an outside stop request while the sources run.
    for (;;) {
      if (options_.stop_flag && options_.stop_flag->load() && !stop_.stop_requested()) {
        report.interrupted = true;
        RequestStop();
      }
      if (options_.progress) PrintProgress(false);
      std::unique_lock lock(done_mu_);
      if (done_cv_.wait_for(lock, std::chrono::milliseconds(20),
                            [&] { return sources_running_ == 0; }))
        break;
    }
    for (auto& t : sources) t.join();
    Drain();
    // Frames a live source still holds go in as room frees. Room may never free: a join
    // downstream can hold its queue full until the end-of-input flush below (a deskew
    // waiting for odometry that stopped with the run). What cannot go in when the graph
    // is idle is dropped, as a live source drops what the graph has no room for.
    for (NodeRt* n : topo_order_) {
      for (;;) {
        size_t before = 0;
        {
          std::lock_guard lock(n->live_mu);
          before = n->live_pending.size();
          if (before == 0) break;
        }
        AdmitLive(*n);
        Drain();
        std::lock_guard lock(n->live_mu);
        if (n->live_pending.size() == before) {
          n->drops.fetch_add(before, std::memory_order_relaxed);
          n->live_pending.clear();
          break;
        }
      }
    }
    // End of input, in topological order: a join decides what it still can, then the
    // node closes; what a node emits on close (or a join on flush) reaches its
    // consumers before their turn.
    for (NodeRt* n : topo_order_) {
      if (!n->source && n->spec->join.policy != JoinPolicy::kNone) {
        std::vector<JoinedSet> sets;
        std::vector<void*> released;
        {
          std::lock_guard lock(n->join_mu);
          if (const int port = n->joiner.Blocker(); port >= 0)
            n->join_blocked_on = n->spec->type->inputs[port].name;
          n->joiner.Flush(sets, released);
        }
        std::vector<Emission> out;
        for (auto& set : sets) ProcessSet(*n, set, 0, out);
        Forward(*n, out);
        Release(released);
        Drain();
      }
      CloseNode(*n);
    }
  }
  // A failed start closes nothing: a sink must not write (an empty file, say) over
  // what an earlier run left; the nodes' destructors release what they hold.

  if (options_.progress) PrintProgress(true);

  const double wall_s = (WallNs() - start_ns_) * 1e-9;
  {
    std::lock_guard lock(errors_mu_);
    report.errors = errors_;
    report.ok = !failed_;
  }
  if (options_.stop_flag && options_.stop_flag->load()) report.interrupted = true;
  report.stats = CollectStats(wall_s);
  return report;
}

RunStats Runtime::Impl::CollectStats(double wall_s) {
  RunStats s;
  s.wall_time_s = wall_s;
  s.threads = threads_;
  s.source_messages = source_messages_.load();
  const int64_t first = first_stamp_.load(), last = last_stamp_.load();
  s.sensor_time_s = last > first ? (last - first) * 1e-9 : 0.0;
  for (auto& n : nodes_) {
    NodeStats ns;
    ns.name = n->spec->name;
    ns.kind = n->replacement ? n->spec->kind + " (replayed)" : n->spec->kind;
    ns.calls = n->calls.load();
    ns.emitted = n->emitted.load();
    ns.errors = n->errors.load();
    ns.drops = n->drops.load();
    ns.join_discarded = n->joiner.discarded();
    ns.join_blocked_on = n->join_blocked_on;
    ns.join_released_on_stall = n->join_released_on_stall;
    ns.queue_depth_max = n->depth_max;
    ns.is_sink = n->is_sink && !n->spec->type->is_source();
    {
      std::lock_guard lock(n->stats_mu);
      ns.latency = Summarize(n->latency_us);
      ns.end_to_end = Summarize(n->end_to_end_us);
    }
    s.nodes.push_back(std::move(ns));
  }
  return s;
}

void Runtime::Impl::WriteTrace(const std::filesystem::path& file) const {
  std::lock_guard lock(trace_mu_);
  const auto failure = base::WriteFileAtomically(file, [&](std::ostream& os) {
    auto ts = [&](int64_t ns) { return (ns - start_ns_) * 1e-3; };
    auto name = [&](int node) { return node >= 0 ? nodes_[node]->spec->name : std::string("?"); };
    os << "{\"displayTimeUnit\":\"ms\",\"traceEvents\":[\n";
    os << R"({"ph":"M","pid":1,"tid":0,"name":"process_name","args":{"name":"navgraph"}})";
    std::set<int> tids;
    for (const auto& e : trace_) tids.insert(e.tid);
    for (int tid : tids) {
      auto it = thread_names_.find(tid);
      const std::string tname =
          it != thread_names_.end() ? it->second : "worker " + std::to_string(tid);
      os << ",\n{\"ph\":\"M\",\"pid\":1,\"tid\":" << tid
         << R"(,"name":"thread_name","args":{"name":")" << tname << "\"}}";
    }
    char buf[512];
    for (const auto& e : trace_) {
      const std::string n = name(e.node);
      switch (e.phase) {
        case 'X':
          std::snprintf(
              buf, sizeof buf,
              R"(,{"ph":"X","pid":1,"tid":%d,"ts":%.3f,"dur":%.3f,"name":"%s","cat":"node","args":{"seq":%llu,"stamp_ns":%lld,"flow":%llu}})",
              e.tid, ts(e.ts_ns), e.dur_ns * 1e-3, n.c_str(),
              static_cast<unsigned long long>(e.seq), static_cast<long long>(e.stamp_ns),
              static_cast<unsigned long long>(e.id));
          break;
        case 'C':
          std::snprintf(
              buf, sizeof buf,
              R"(,{"ph":"C","pid":1,"tid":%d,"ts":%.3f,"name":"queue %s","args":{"depth":%llu}})",
              e.tid, ts(e.ts_ns), n.c_str(), static_cast<unsigned long long>(e.id));
          break;
        case 'D':  // a drop: the node's running drop count
          std::snprintf(
              buf, sizeof buf,
              R"(,{"ph":"C","pid":1,"tid":%d,"ts":%.3f,"name":"drops %s","args":{"drops":%llu}})",
              e.tid, ts(e.ts_ns), n.c_str(), static_cast<unsigned long long>(e.id));
          break;
        default:  // a hop's flow: start in the producer's slice, end in the consumer's
          std::snprintf(
              buf, sizeof buf,
              R"(,{"ph":"%c","pid":1,"tid":%d,"ts":%.3f,"name":"hop","cat":"flow","id":%llu%s})",
              e.phase, e.tid, ts(e.ts_ns), static_cast<unsigned long long>(e.id),
              e.phase == 's' ? "" : R"(,"bp":"e")");
      }
      os << "\n" << buf;
    }
    // Final counters: drops per node.
    const int64_t end = WallNs();
    for (const auto& n : nodes_) {
      std::snprintf(
          buf, sizeof buf,
          R"(,{"ph":"C","pid":1,"tid":0,"ts":%.3f,"name":"drops %s","args":{"drops":%llu}})",
          ts(end), n->spec->name.c_str(), static_cast<unsigned long long>(n->drops.load()));
      os << "\n" << buf;
    }
    os << "\n]}\n";
  });
  if (failure) throw std::runtime_error("trace file " + file.string() + ": " + failure->message());
}

Runtime::Runtime(const GraphSpec& graph, RunOptions options)
    : impl_(std::make_unique<Impl>(graph, std::move(options))) {}
Runtime::~Runtime() = default;
RunReport Runtime::Run() { return impl_->Run(); }
void Runtime::RequestStop() { impl_->RequestStop(); }
void Runtime::WriteTrace(const std::filesystem::path& file) const { impl_->WriteTrace(file); }

}  // namespace navgraph::engine
