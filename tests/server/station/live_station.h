// A ground station with its episode store behind the real HTTP/WebSocket edge on a free port, for
// the tests that talk to it as a browser does. Going out of scope stops the edge, then ends the
// station (its flights) and the store, and only then frees the edge.
//
//   auto live = std::make_unique<testing::LiveStation>(db, station_options);
//   testing::WsClient ws(live->http->port());
#pragma once

#include <filesystem>
#include <memory>

#include "server/station/episode_store.h"
#include "server/station/ground_station.h"
#include "server/station/http_server.h"

namespace skytopia::server::testing {

struct LiveStation {
  LiveStation(const std::filesystem::path& db, station::StationOptions so,
              station::ServerOptions ho = {})
      : store(std::make_unique<station::EpisodeStore>(db.string())),
        station(std::make_unique<station::GroundStation>(std::move(so), store.get())) {
    ho.port = 0;
    http = std::make_unique<station::HttpServer>(ho, station.get());
    http->start();
  }
  // The station goes while the stopped edge still exists: its flights and fan-out may still hold
  // connections of the edge until they are joined.
  ~LiveStation() {
    http->stop();
    station.reset();
    store.reset();
  }

  std::unique_ptr<station::EpisodeStore> store;
  std::unique_ptr<station::GroundStation> station;
  std::unique_ptr<station::HttpServer> http;
};

}  // namespace skytopia::server::testing
