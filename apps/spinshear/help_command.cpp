// spinshear help: the help topics (campaign keys, units) cut from the docs at build time, and
// any command's --help by name, so that `help` and the man pages show the same texts.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "help.hpp"

namespace spinshear::apps {

namespace {

std::string topic_names() {
  std::string names;
  for (const HelpTopic& t : help_topics())
    names += (names.empty() ? "" : ", ") + std::string(t.name);
  return names;
}

std::string command_names(const CLI::App& app) {
  std::string names;
  for (const CLI::App* c : app.get_subcommands({}))
    names += (names.empty() ? "" : ", ") + c->get_name();
  return names;
}

void print_index(const CLI::App& root) {
  std::cout << "spinshear help TOPIC   one of the topics below\n"
               "spinshear help COMMAND the same as spinshear COMMAND --help\n\ntopics:\n";
  for (const HelpTopic& t : help_topics())
    std::cout << "  " << t.name << std::string(t.name.size() < 16 ? 16 - t.name.size() : 1, ' ')
              << t.summary << " (from " << t.sources << ")\n";
  std::cout << "\ncommands: " << command_names(root) << "\n";
}

void run_help(const CLI::App& root, const std::vector<std::string>& words) {
  if (words.empty()) return print_index(root);
  if (words.size() == 1)
    for (const HelpTopic& t : help_topics())
      if (t.name == words[0]) {
        std::cout << t.text << "\n(spinshear help " << t.name << ": from " << t.sources
                  << ", installed in share/doc/spinshear/docs)\n";
        return;
      }
  const CLI::App* command = &root;
  std::string parents;  // "spinshear report" for `help report cost`: its usage line
  for (const std::string& word : words) {
    const CLI::App* next = nullptr;
    for (const CLI::App* c : command->get_subcommands({}))
      if (c->get_name() == word) next = c;
    if (!next)
      throw CLI::ValidationError("help", "no topic or command '" + word +
                                             "' (topics: " + topic_names() +
                                             "; commands: " + command_names(*command) + ")");
    parents += (parents.empty() ? "" : " ") + command->get_name();
    command = next;
  }
  std::cout << command->help(parents);
}

}  // namespace

void add_help_command(CLI::App& app) {
  auto words = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand(
      "help",
      "Help topics cut from the docs (campaign-keys, units) or a command's --help: "
      "spinshear help TOPIC | COMMAND [SUBCOMMAND]");
  cmd->add_option("topic", *words, "a topic or a command (none: list the topics)");
  const CLI::App* root = &app;
  cmd->callback([root, words]() { run_help(*root, *words); });
}

}  // namespace spinshear::apps
