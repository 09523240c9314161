#pragma once
// `spinshear help [TOPIC|COMMAND...]`: the topics are excerpts of the docs embedded at build
// time (the list and where each excerpt starts and ends: cmake/help_topics.cmake), a command
// prints its own --help.
#include <CLI/CLI.hpp>
#include <span>
#include <string_view>

namespace spinshear::apps {

struct HelpTopic {
  std::string_view name;
  std::string_view summary;
  std::string_view sources;  ///< the docs the text is cut from, e.g. "docs/campaigns.md"
  std::string_view text;
};

/// Every help topic, generated from the docs by cmake/embed_help.cmake.
std::span<const HelpTopic> help_topics();

void add_help_command(CLI::App& app);

}  // namespace spinshear::apps
