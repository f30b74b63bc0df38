// Flag values the verbs share: comma-separated numbers and words.
//
//   std::vector<float> p = cli::parse_numbers("1,2.5,3", "--pose");
//   std::vector<std::string> ids = cli::split_list("indoor-01,,urban-02");   // two ids
//   std::vector<eval::GoalMode> m = cli::parse_modes("point,free", "--modes");
//   cli::make_file_folder("runs/enc/encoder.pt", "encoder file");   // before a long run
#pragma once

#include <string>
#include <vector>

#include "engine/eval/agent.h"

namespace skytopia::server::cli {

/// Comma-separated finite numbers; throws core::InputError naming `input` on anything else.
std::vector<float> parse_numbers(const std::string& text, const std::string& input);

/// Comma-separated words, empty items dropped.
std::vector<std::string> split_list(const std::string& text);

/// Comma-separated goal modes (point, image, free), at least one; throws core::InputError naming
/// `input` otherwise.
std::vector<eval::GoalMode> parse_modes(const std::string& text, const std::string& input);

/// Makes the folder of the file `path` that a long run writes at its end, so a bad path fails at
/// the start; throws core::InputError naming `path` (a `what`) when it cannot be written there.
void make_file_folder(const std::string& path, const std::string& what);

}  // namespace skytopia::server::cli
