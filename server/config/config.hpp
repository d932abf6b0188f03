#pragma once
/// @file The service configuration: built-in defaults < config file < command-line flags.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "engine/control/controller_config.hpp"
#include "engine/plant/plant_params.hpp"
#include "engine/rt/interlocks.hpp"
#include "engine/rt/pacing.hpp"
#include "engine/sysid/identification_result.hpp"
#include "server/config/io_config.hpp"

namespace shakelab::server {

struct ServerSettings {
  std::string bind = "127.0.0.1";
  int port = 8080;
  std::string data_dir = "data";
  /// The archive: "" = sqlite DATA_DIR/shakelab.db; sqlite:///PATH; or
  /// postgresql://USER@HOST:PORT/DB (password from PGPASSFILE / ~/.pgpass, never here).
  std::string archive;
  std::string log_level = "info";
  std::string log_format = "text";      ///< text | json (one object per line)
  rt::Pacing pace = rt::Pacing::kFast;  ///< "fast" | "realtime" (rt::Pacing's name table)
  std::size_t body_limit_bytes = 32u << 20;
  double request_timeout_s = 30.0;
  /// Origins a browser may open the telemetry WebSocket from. "self" is the server's own
  /// origin, http://<bind>:<port> (and http://localhost:<port> on a loopback bind), taken from
  /// the configuration, never from the request.
  std::vector<std::string> allowed_origins{"self"};
  /// Open connections (HTTP and WebSocket) at most; one more is answered 503 and closed.
  std::size_t max_connections = 1024;
  /// Memory one job may need (recording, drive, signals to archive; engine/jobs/job_memory):
  /// an identification, a run or a spec's reference above it is refused with 422.
  std::size_t job_memory_budget_bytes = std::size_t{1} << 30;

  std::string web_root;  ///< web monitor files; "" = the source tree's clients/web
};

/// The shake table this server drives: its name is stamped on every record it archives, so
/// several servers can share one archive (storage/archive.hpp).
struct TableSettings {
  std::string name = "table-1";  ///< 1..64 of A-Z a-z 0-9 . _ -
};

struct ControllerDefaults {
  control::Variant variant = control::Variant::kImproved;
  control::TvcGains tvc_gains;
  double velocity_crossover_hz = 2.0;
  double fade_in_s = 0.25;
  double fade_out_s = 0.25;
  double rest_tolerance = 0.02;  ///< jobs::RunInputs::rest_tolerance
  control::IfShaping if_shaping;
};

struct TelemetrySettings {
  double frame_rate_hz = 25.0;
  double max_sample_rate_hz = 1000.0;
  int client_queue_frames = 64;
};

struct Config {
  ServerSettings server;
  TableSettings table;
  plant::PlantParams plant;
  PlantIoSettings plant_io;  ///< plant.kind, plant.udp, plant.channels
  IoUnitSettings io_unit;    ///< the emulator (shakelab io-unit)
  sysid::IdentificationSettings identification;
  ControllerDefaults controller;
  /// The engine's own limits (defaults typed once, in rt::InterlockLimits). valve_limit_v is
  /// the plant's valve_input_limit_v and rms_abort_m_s2 each spec's: the file sets neither.
  rt::InterlockLimits interlocks;
  TelemetrySettings telemetry;
  std::string source_file;  ///< the file it was read from, "" for built-in defaults
};

/// Reads a JSON-with-comments config file over the built-in defaults. Throws
/// std::runtime_error naming the file and the key on an unknown key, a wrong type or a value
/// out of range.
Config load_config(const std::string& path);

/// The same from the file's text; `path` names it in messages (the config fuzz target).
Config parse_config(std::string_view text, const std::string& path);

/// Checks cross-field consistency (stroke limit inside the end stops, ...). Throws
/// std::runtime_error naming the key.
void validate_config(const Config& config);

}  // namespace shakelab::server
