// A recorded flight, or every run of a comparison, from the episode store into MCAP on the channels
// of flight_channels.h.
//
//   station::EpisodeStore store(db, station::EpisodeStore::Access::kReadOnly);
//   const mcap::Recording r = mcap::episode_recording(store, 42);  // or comparison_recording
//   const mcap::Summary s = mcap::write_mcap_file(
//       "42.mcap", [&](mcap::McapWriter& w) { mcap::write_recording(store, r, &w); });
//   std::vector<uint8_t> download = mcap::recording_bytes(store, r);   // or in memory
//
// Times. A message's log time is its step's time (simulated seconds since the start) in ns. A
// camera frame takes the time of the step it was rendered before (step × control period when that
// step has no row); the goal, the planned path and the camera's mount on the body are logged once
// at the run's first step time. The runs of a comparison fly the same episode from time 0, so
// their messages line up on one timeline.
// Topics. One episode's are flight_channels()'s ("/pose"). In a comparison every run gets its own
// with its agent's name in front ("/skytopia/pose"), and "/<agent>-<id>" for a second run of an
// agent. Each channel's metadata names its run: episode (the store's id), agent, scene.
// Order. Messages are written in log-time order, runs in order at equal times; frames are read from
// the store one at a time, so memory holds one chunk, not the episode.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "server/mcap/mcap_writer.h"
#include "server/station/episode_store.h"

namespace skytopia::server::mcap {

struct Recording {
  std::vector<station::EpisodeRow> runs;  ///< in the order they were flown
  bool prefix_topics = false;             ///< a comparison's: "/<agent>/pose"
};

/// The episode `id`; throws core::InputError naming "episode <id>" when the store has none.
Recording episode_recording(const station::EpisodeStore& store, int64_t id);
/// Every run of `comparison`; throws core::InputError naming "comparison <id>" when it has none.
Recording comparison_recording(const station::EpisodeStore& store, const std::string& comparison);

/// Writes the recording's schemas, channels and messages. Throws core::InputError naming the
/// episode when its stored episode JSON cannot be read or a step's time is not a time.
void write_recording(const station::EpisodeStore& store, const Recording& recording,
                     McapWriter* writer);

/// The whole MCAP file of a recording in memory, for an HTTP download (a 60 s flight is about
/// 33 MB). Throws as write_recording does.
std::vector<uint8_t> recording_bytes(const station::EpisodeStore& store,
                                     const Recording& recording);

}  // namespace skytopia::server::mcap
