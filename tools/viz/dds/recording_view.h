// Turns a recording back into what render draws: the forest frames and agent poses of one
// episode as published by fire_server, the station from base_station, the title from the result
// and the agents' status.
#pragma once

#include <cstdint>
#include <vector>

#include "tools/viz/episode_view.h"
#include "tools/viz/recording.h"

namespace firefleet::viz {

// Episode numbers that have at least one forest frame in the recording, ascending.
std::vector<std::uint32_t> RecordedEpisodes(const RecordingReader& recording);

// The view of episode `episode` (-1 = the first recorded one). Poses come from the camera
// images the server sends each agent at every step (the true poses); a step whose image is
// missing keeps the agent's previous pose. Throws firefleet::Error when the episode has no
// forest frame or a sample does not decode.
EpisodeView ViewOfRecording(const RecordingReader& recording, std::int64_t episode = -1);

}  // namespace firefleet::viz
