#include "bench/campaign/mpi/mpi_runner.hpp"

#include <cstdlib>
#include <string>

#ifdef CALBENCH_HAVE_MPI
#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <cstdint>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "bench/campaign/lab_evaluator.hpp"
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

// An evaluation as a message, and back; NaN (an unknown sd) travels as CBOR's NaN.
json evaluation_message(const calibration::Evaluation& e) {
  json quantities = json::array();
  for (const auto& q : e.quantities)
    quantities.push_back({{"name", q.name}, {"mean", q.mean}, {"sd", q.sd}, {"n", q.n}, {"samples", q.samples}});
  return {{"status", std::string(calibration::status_name(e.status))},
          {"error", bytes(e.error)},
          {"detail", bytes(e.detail)},
          {"record", bytes(e.record)},
          {"artefacts", e.artefacts.string()},
          {"wall_seconds", e.wall_seconds},
          {"quantities", quantities}};
}

calibration::Evaluation evaluation_from_message(const json& m) {
  calibration::Evaluation e;
  const auto status = m.at("status").get<std::string>();
  e.status = status == "done"       ? calibration::EvaluationStatus::done
             : status == "rejected" ? calibration::EvaluationStatus::rejected
                                    : calibration::EvaluationStatus::failed;
  e.error = text(m.at("error"));
  e.detail = text(m.at("detail"));
  e.record = text(m.at("record"));
  e.artefacts = m.at("artefacts").get<std::string>();
  e.wall_seconds = m.at("wall_seconds").get<double>();
  for (const auto& q : m.at("quantities")) {
    calibration::Quantity v;
    v.name = q.at("name").get<std::string>();
    v.mean = q.at("mean").get<double>();
    v.sd = q.at("sd").get<double>();
    v.n = q.at("n").get<int>();
    v.samples = q.at("samples").get<std::vector<double>>();
    e.quantities.push_back(std::move(v));
  }
  return e;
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
  for (std::size_t id : busy_with_) n += id != 0;
  return n;
}

class Master::Pool : public calibration::Evaluator {
 public:
  Pool(Master& master, LabTestSettings settings) : master_(master), settings_(std::move(settings)) {}
  std::vector<std::string> parameters() const override { return settings_.keys; }
  std::vector<std::string> quantities() const override {
    std::vector<std::string> out;
    for (const auto& r : settings_.responses) out.push_back(r.name);
    return out;
  }
  calibration::Evaluation evaluate(const calibration::Point& point) override {
    calibration::Evaluation out;
    calibration::BatchHooks hooks;
    hooks.finished = [&](std::size_t, const calibration::Evaluation& e) {
      out = e;
      return true;
    };
    evaluate_batch({point}, 1, hooks);
    return out;
  }
  /// One point per idle worker at a time; `jobs` is the number of workers.
  void evaluate_batch(const std::vector<calibration::Point>& points, int jobs,
                      const calibration::BatchHooks& hooks) override;

 private:
  Master& master_;
  LabTestSettings settings_;
};

void Master::Pool::evaluate_batch(const std::vector<calibration::Point>& points, int /*jobs*/,
                                  const calibration::BatchHooks& hooks) {
  Master& m = master_;
  const json settings = settings_json(settings_);
  std::size_t next = 0;
  bool more = true;
  while (true) {
    for (int r = 1; r < m.size_ && more && next < points.size(); ++r) {
      const auto ri = static_cast<std::size_t>(r);
      if (!m.ready_[ri] || m.stopped_[ri] || m.busy_with_[ri] != 0) continue;
      const std::size_t i = next++;
      if (hooks.started) hooks.started(i);
      const auto& p = points[i];
      send(r, tag_work,
           {{"job", i + 1},
            {"settings", settings},
            {"point", {{"values", p.values}, {"seed", p.seed}, {"artefacts", p.artefacts.string()}}}});
      m.busy_with_[ri] = i + 1;
    }
    if (m.busy() == 0 && (next >= points.size() || !more)) break;
    const auto probed = poll(MPI_ANY_SOURCE);
    if (!probed) {
      std::this_thread::sleep_for(poll_interval);
      continue;
    }
    const json message = receive(*probed);
    const auto source = static_cast<std::size_t>(probed->MPI_SOURCE);
    if (probed->MPI_TAG == tag_ready) {
      m.ready_[source] = true;
      continue;
    }
    if (probed->MPI_TAG != tag_result)
      throw std::runtime_error("rank 0 got an unexpected message (tag " + std::to_string(probed->MPI_TAG) + ")");
    const auto job = message.at("job").get<std::size_t>();
    if (job != m.busy_with_[source])
      throw std::runtime_error("rank " + std::to_string(source) + " returned point " + std::to_string(job) +
                               " but was given point " + std::to_string(m.busy_with_[source]));
    calibration::Evaluation e = evaluation_from_message(message);
    e.worker = "rank " + std::to_string(source);
    m.busy_with_[source] = 0;
    ++m.runs_per_rank_[source];
    if (hooks.finished && !hooks.finished(job - 1, e)) more = false;
  }
}

RunnerReport Master::run_pending(CampaignFolder& folder, const RunnerOptions& options) {
  Pool pool(*this, lab_settings(folder.campaign));
  return evaluate_pending(folder, options, pool, workers(), ProgressStyle::per_run);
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
  send(0, tag_ready, json());
  while (true) {
    const auto probed = poll(0);
    if (!probed) {
      std::this_thread::sleep_for(poll_interval);
      continue;
    }
    const json message = receive(*probed);
    if (probed->MPI_TAG == tag_stop) return;
    calibration::Evaluation e;
    try {
      LabTestEvaluator evaluator(settings_from_json(message.at("settings")));
      const json& p = message.at("point");
      e = evaluator.evaluate({p.at("values").get<std::vector<double>>(), p.at("seed").get<std::uint64_t>(),
                              p.at("artefacts").get<std::string>()});
    } catch (const std::exception& ex) {
      // The run fails, the worker goes on: a full disk on one node is not the campaign's end.
      e = calibration::Evaluation{};
      e.error = "rank " + std::to_string(session.rank()) + " could not run it: " + ex.what();
    }
    json message_out = evaluation_message(e);
    message_out["job"] = message.at("job");
    send(0, tag_result, message_out);
  }
}

#endif

}  // namespace calbench::campaign::mpi
