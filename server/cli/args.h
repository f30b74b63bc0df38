// Flag values the verbs share: comma-separated numbers and words.
//
//   std::vector<float> p = cli::parse_numbers("1,2.5,3", "--pose");
//   std::vector<std::string> ids = cli::split_list("indoor-01,,urban-02");   // two ids
#pragma once

#include <string>
#include <vector>

namespace skytopia::server::cli {

/// Comma-separated finite numbers; throws core::InputError naming `input` on anything else.
std::vector<float> parse_numbers(const std::string& text, const std::string& input);

/// Comma-separated words, empty items dropped.
std::vector<std::string> split_list(const std::string& text);

}  // namespace skytopia::server::cli
