#include "bench/campaign/mpi/mpi_runner.hpp"

#include <cstdlib>
#include <string>

#ifdef CALBENCH_HAVE_MPI
#include <mpi.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdint>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "bench/version.hpp"
#endif

namespace calbench::campaign::mpi {

std::optional<int> launcher_rank() {
  // Open MPI's mpirun; PMIx (Open MPI 4+, srun --mpi=pmix); PMI-1/2 (MPICH's hydra, srun --mpi=pmi2).
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
    if (const char* v = std::getenv(name); v && *v) {
      try {
        return std::stoi(v);
      } catch (const std::exception&) {
      }
    }
  return std::nullopt;
}

bool available() {
#ifdef CALBENCH_HAVE_MPI
  return true;
#else
  return false;
#endif
}

#ifdef CALBENCH_HAVE_MPI

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

enum Tag : int { tag_ready = 1, tag_result = 2, tag_work = 3, tag_stop = 4 };

// Rank 0 waits for results of runs that take seconds to hours: a 10 ms poll costs nothing and
// keeps its core free for a simulation.
constexpr auto poll_interval = std::chrono::milliseconds(10);

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Messages are CBOR; texts read from files (result JSON, the tail of a stderr that may end inside
// a UTF-8 sequence) travel as bytes, so they arrive exactly as the serial runner would store them.
json bytes(const std::string& s) { return json::binary(std::vector<std::uint8_t>(s.begin(), s.end())); }
std::string text(const json& j) {
  const auto& b = j.get_binary();
  return std::string(b.begin(), b.end());
}

void send(int destination, int tag, const json& message) {
  const std::vector<std::uint8_t> buffer = message.is_null() ? std::vector<std::uint8_t>{} : json::to_cbor(message);
  MPI_Send(buffer.data(), static_cast<int>(buffer.size()), MPI_BYTE, destination, tag, MPI_COMM_WORLD);
}

// The next message from `source` (MPI_ANY_SOURCE: anyone), if one has arrived.
std::optional<MPI_Status> poll(int source) {
  int flag = 0;
  MPI_Status status;
  MPI_Iprobe(source, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
  if (!flag) return std::nullopt;
  return status;
}

json receive(const MPI_Status& probed) {
  int n = 0;
  MPI_Get_count(&probed, MPI_BYTE, &n);
  std::vector<std::uint8_t> buffer(static_cast<std::size_t>(n));
  MPI_Recv(buffer.data(), n, MPI_BYTE, probed.MPI_SOURCE, probed.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return buffer.empty() ? json() : json::from_cbor(buffer);
}

}  // namespace

Session::Session() {
  MPI_Init(nullptr, nullptr);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

Session::~Session() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

void Session::abort(int code) const {
  std::fflush(nullptr);
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);
}

Master::Master(const Session& session)
    : size_(session.size()),
      ready_(static_cast<std::size_t>(session.size()), false),
      stopped_(static_cast<std::size_t>(session.size()), false),
      busy_with_(static_cast<std::size_t>(session.size()), 0),
      runs_per_rank_(static_cast<std::size_t>(session.size()), 0) {}

int Master::busy() const {
  int n = 0;
  for (int id : busy_with_) n += id != 0;
  return n;
}

RunnerReport Master::run_pending(CampaignFolder& folder, const RunnerOptions& options) {
  const Campaign& c = folder.campaign;
  Database& db = folder.db;
  RunnerReport report;
  report.jobs = workers();
  report.reset_running = db.reset_running();
  if (options.retry_failed) db.reset_failed();
  std::vector<RunRow> queue;
  for (auto& r : db.runs())
    if (r.status == "pending") queue.push_back(std::move(r));
  const fs::path dir = fs::absolute(folder.dir);
  const double start = now_seconds();
  std::size_t next = 0;
  std::string input_error;
  while (true) {
    for (int r = 1; r < size_ && input_error.empty() && next < queue.size(); ++r) {
      const auto ri = static_cast<std::size_t>(r);
      if (!ready_[ri] || stopped_[ri] || busy_with_[ri] != 0) continue;
      const RunRow& row = queue[next++];
      const fs::path artefacts = run_folder(row.run_id);
      db.mark_running(row.run_id, utc_timestamp(), artefacts.string(), calbench::version);
      const fs::path out = dir / artefacts;
      send(r, tag_work,
           {{"run_id", row.run_id}, {"out", out.string()}, {"response", c.response},
            {"args", run_arguments(c, row, out)}});
      busy_with_[ri] = row.run_id;
      ++report.launched;
    }
    if (busy() == 0 && (next >= queue.size() || !input_error.empty())) break;
    const auto probed = poll(MPI_ANY_SOURCE);
    if (!probed) {
      std::this_thread::sleep_for(poll_interval);
      continue;
    }
    const json message = receive(*probed);
    const auto source = static_cast<std::size_t>(probed->MPI_SOURCE);
    if (probed->MPI_TAG == tag_ready) {
      ready_[source] = true;
      continue;
    }
    if (probed->MPI_TAG != tag_result)
      throw std::runtime_error("rank 0 got an unexpected message (tag " + std::to_string(probed->MPI_TAG) + ")");
    const int run_id = message.at("run_id").get<int>();
    if (run_id != busy_with_[source])
      throw std::runtime_error("rank " + std::to_string(source) + " returned run " + std::to_string(run_id) +
                               " but was given run " + std::to_string(busy_with_[source]));
    RunOutcome outcome;
    if (!message.at("response").is_null()) outcome.response = message["response"].get<double>();
    outcome.result_json = text(message.at("result_json"));
    outcome.error = text(message.at("error"));
    outcome.stderr_tail = text(message.at("stderr_tail"));
    outcome.rejected_input = message.at("rejected_input").get<bool>();
    outcome.wall_seconds = message.at("wall_seconds").get<double>();
    // As run_pending: status 2 before any run is done means the campaign's input is wrong.
    if (outcome.rejected_input && input_error.empty() && db.counts().done == 0)
      input_error = rejected_input_message(c, run_id, outcome);
    const bool ok = outcome.response.has_value();
    db.mark_finished(run_id, ok ? "done" : "failed", outcome.response, outcome.result_json, utc_timestamp(),
                     outcome.wall_seconds, outcome.error);
    (ok ? report.done : report.failed) += 1;
    busy_with_[source] = 0;
    ++runs_per_rank_[source];
    if (options.show_progress) {
      const auto counts = db.counts();
      std::fprintf(stderr, "campaign %s: %d/%d done, %d failed, %d running, %d pending; %.0f s (run %d %s on rank %zu in %.1f s)\n",
                   c.name.c_str(), counts.done, counts.total(), counts.failed, counts.running, counts.pending,
                   now_seconds() - start, run_id, ok ? "done" : "failed", source, outcome.wall_seconds);
      std::fflush(stderr);
    }
  }
  report.wall_seconds = now_seconds() - start;
  report.counts = db.counts();
  if (!input_error.empty()) throw std::invalid_argument(input_error);
  return report;
}

void Master::stop_workers() {
  if (busy() != 0) throw std::logic_error("stop_workers while a worker is busy");
  for (int r = 1; r < size_; ++r) {
    const auto ri = static_cast<std::size_t>(r);
    if (stopped_[ri]) continue;
    // Its `ready` first, so no message is left unreceived at MPI_Finalize.
    while (!ready_[ri]) {
      const auto probed = poll(r);
      if (!probed) {
        std::this_thread::sleep_for(poll_interval);
        continue;
      }
      receive(*probed);
      if (probed->MPI_TAG != tag_ready)
        throw std::runtime_error("rank " + std::to_string(r) + " sent tag " + std::to_string(probed->MPI_TAG) +
                                 " before it was ready");
      ready_[ri] = true;
    }
    send(r, tag_stop, json());
    stopped_[ri] = true;
  }
}

void worker(const Session& session) {
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  send(0, tag_ready, json());
  while (true) {
    const auto probed = poll(0);
    if (!probed) {
      std::this_thread::sleep_for(poll_interval);
      continue;
    }
    const json message = receive(*probed);
    if (probed->MPI_TAG == tag_stop) return;
    const int run_id = message.at("run_id").get<int>();
    RunOutcome outcome;
    try {
      const fs::path out = message.at("out").get<std::string>();
      const LaunchedRun child = launch_run(exe, message.at("args").get<std::vector<std::string>>(), out);
      int status = 0;
      while (waitpid(child.pid, &status, 0) < 0)
        if (errno != EINTR) throw std::runtime_error("waitpid failed");
      outcome = run_outcome(status, out, message.at("response").get<std::string>(), now_seconds() - child.start);
    } catch (const std::exception& e) {
      // The run fails, the worker goes on: a full disk on one node is not the campaign's end.
      outcome = RunOutcome{};
      outcome.error = "rank " + std::to_string(session.rank()) + " could not run it: " + e.what();
    }
    send(0, tag_result,
         {{"run_id", run_id},
          {"response", outcome.response ? json(*outcome.response) : json(nullptr)},
          {"result_json", bytes(outcome.result_json)},
          {"error", bytes(outcome.error)},
          {"stderr_tail", bytes(outcome.stderr_tail)},
          {"rejected_input", outcome.rejected_input},
          {"wall_seconds", outcome.wall_seconds}});
  }
}

#endif

}  // namespace calbench::campaign::mpi
