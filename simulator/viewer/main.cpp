// fleet_view: a flight in the browser. Live, it reads the run's DDS domain (readers only); replaying,
// the run directory. It serves the page (three.js, uPlot) and a WebSocket stream of frames.
// Exit status: 0 stopped by SIGINT/SIGTERM (or --help/--version); 1 bad input or error.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "config/loader/mission.hpp"
#include "idl/transport/domain.hpp"
#include "idl/transport/process.hpp"
#include "simulator/viewer/live_feed.hpp"
#include "simulator/viewer/run_replay.hpp"
#include "simulator/viewer/view_model.hpp"
#include "simulator/viewer/web_server.hpp"

namespace {

namespace fs = std::filesystem;
constexpr int kExitBadInput = 1;
constexpr int kDefaultPort = 8780;

/// The built page: --www, else beside the program (a build tree: bin/../view_page; installed:
/// PREFIX/bin/../share/fleet/view). Throws naming where it looked and how to build it.
fs::path FindPage(const std::optional<std::string>& given) {
  std::vector<fs::path> candidates;
  if (given) {
    candidates.push_back(*given);
  } else {
    const fs::path bin = fs::read_symlink("/proc/self/exe").parent_path();
    candidates = {bin / ".." / "view_page", bin / ".." / "share" / "fleet" / "view"};
  }
  for (const fs::path& dir : candidates) {
    if (fs::exists(dir / "index.html") && fs::exists(dir / "app.js")) return fs::weakly_canonical(dir);
  }
  std::string looked;
  for (const fs::path& dir : candidates) looked += (looked.empty() ? "" : ", ") + fs::weakly_canonical(dir).string();
  throw std::runtime_error("the page is not built (no index.html and app.js in " + looked +
                           "): build it with scripts/view.sh --build (npm ci, then esbuild, into the build tree)");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fleet_view: a flight in the browser, live from its DDS domain or replayed from its run directory"};
  std::optional<std::string> run_dir, www;
  std::string mission_file;
  std::optional<int> domain;
  fleet::view::WebServer::Options server;
  server.port = kDefaultPort;
  double speed = 1.0;
  std::string log_level = "info";
  auto* source = app.add_option_group("source", "what to show (one of them)");
  auto* replay_option = source->add_option("--replay", run_dir, "replay this run directory (run_mission.sh --out)")
                         ->check(CLI::ExistingDirectory);
  auto* mission_option = source->add_option("--mission", mission_file, "live: the mission flying (YAML)")
                             ->check(CLI::ExistingFile);
  source->require_option(1);
  app.add_option("--domain", domain, "live: the run's DDS domain id (default: $FLEET_DOMAIN, else 0)")
      ->needs(mission_option);
  std::optional<std::string> run_id;
  fleet::dds_edge::AddRunOption(app, run_id);
  app.add_option("--speed", speed, "replay: simulation seconds per wall second")
      ->capture_default_str()->check(CLI::Range(0.01, 1000.0))->needs(replay_option);
  app.add_option("--port", server.port, "HTTP and WebSocket port (0: any free one)")
      ->capture_default_str()->check(CLI::Range(0, 65535));
  app.add_option("--host", server.host, "address to listen on (IPv4)")->capture_default_str();
  app.add_option("--rate", server.rate, "frames per second to each browser at most")
      ->capture_default_str()->check(CLI::Range(1.0, 60.0));
  app.add_option("--www", www, "the built page (default: beside the program)")->check(CLI::ExistingDirectory);
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|off");
  app.footer("Prints \"serving http://HOST:PORT/\" on stdout once it listens. Exit status: 0 stopped by SIGINT/SIGTERM, "
             "or --help/--version; 1 bad input (a command-line error, a missing or malformed mission, a directory "
             "that is not a run directory, a page not built) or error (e.g. the port is in use).");
  if (const int rc = fleet::dds_edge::ParseCommandLine(app, argc, argv, kExitBadInput); rc >= 0) return rc;

  try {
    fleet::dds_edge::InitLogging("view", log_level);
    fleet::dds_edge::InstallStopHandlers();
    server.www = FindPage(www);
    std::mutex mutex;  // the model: the DDS handlers write it, the server's thread reads it
    std::optional<fleet::mission::Mission> mission;
    std::unique_ptr<fleet::view::RunRecord> record;
    std::unique_ptr<fleet::view::ViewModel> model;
    std::unique_ptr<fleet::view::Replay> replay;
    if (run_dir) {
      record = std::make_unique<fleet::view::RunRecord>(fleet::view::LoadRun(*run_dir));
      model = std::make_unique<fleet::view::ViewModel>("replay", record->title);
      model->SetSpeed(speed);
      replay = std::make_unique<fleet::view::Replay>(*record, *model);
      for (const std::string& note : record->notes) spdlog::warn("{}", note);
      spdlog::info("replaying {}: {:.1f} s of flight ({} states) at {}x, from the first browser's connection",
                   *run_dir, record->t_end - record->t_begin, record->states.size(), speed);
    } else {
      mission = fleet::mission::LoadMission(mission_file);
      model = std::make_unique<fleet::view::ViewModel>("live", mission->name);
    }
    // The replay's clock starts with the first browser, so that it is watched from its start.
    std::optional<std::chrono::steady_clock::time_point> replay_start;
    fleet::view::WebServer web(
        server,
        [&](std::uint64_t clients_seen) {
          if (!replay || clients_seen == 0) return;
          const auto now = std::chrono::steady_clock::now();
          if (!replay_start) replay_start = now;
          const double elapsed = std::chrono::duration<double>(now - *replay_start).count();
          std::lock_guard<std::mutex> lock(mutex);
          replay->AdvanceTo(replay->t_begin() + elapsed * speed);
        },
        [&](fleet::view::ClientCursor& cursor) {
          std::lock_guard<std::mutex> lock(mutex);
          return model->Frame(cursor);
        });
    // Joins the domain only once the port is ours: a port in use fails before any DDS traffic. The
    // run is waited for on a thread of its own while the page is served (it may not fly yet).
    std::unique_ptr<fleet::view::LiveFeed> feed;
    std::string failure;  // the joiner's error: main() exits 1 with it
    std::thread joiner;
    struct JoinOnExit {  // also when an exception leaves main's try block first
      std::thread& thread;
      ~JoinOnExit() {
        if (!thread.joinable()) return;
        fleet::dds_edge::StopRequested() = true;
        thread.join();
      }
    } join_on_exit{joiner};
    if (mission) {
      const int domain_id = fleet::dds_edge::ResolveDomainId(domain);
      joiner = std::thread([&, domain_id] {
        try {
          const std::optional<std::string> run =
              fleet::view::WaitForRun(domain_id, mission_file, run_id, fleet::dds_edge::StopRequested());
          if (!run) return;  // stopped first
          auto made = std::make_unique<fleet::view::LiveFeed>(*mission, domain_id, *model, mutex);
          {
            std::lock_guard<std::mutex> lock(mutex);
            feed = std::move(made);
            if (!run->empty()) model->SetTitle(mission->name + " · run " + *run);
          }
          spdlog::info("live: {}mission {} on DDS domain {} (readers only)", run->empty() ? "" : "run " + *run + " of ",
                       mission->name, domain_id);
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mutex);
          failure = e.what();
          fleet::dds_edge::StopRequested() = true;
        }
      });
    }
    std::printf("serving http://%s:%d/\n", server.host.c_str(), web.port());
    std::fflush(stdout);
    spdlog::info("serving http://{}:{}/ (the page from {})", server.host, web.port(), server.www.string());
    web.Run(fleet::dds_edge::StopRequested());
    if (joiner.joinable()) joiner.join();  // the run's search ends within its listening time
    spdlog::info("stopped: {} frames to {} browser connection(s)", web.frames_sent(), web.clients_seen());
    if (!failure.empty()) {
      spdlog::error("{}", failure);
      return 1;
    }
    if (feed && feed->rejected() > 0) spdlog::warn("{} samples refused", feed->rejected());
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
