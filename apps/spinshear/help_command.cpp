// spinshear help: the help topics (campaign keys, units) cut from the docs at build time, and
// any command's --help by name, so that `help` and the man pages show the same texts.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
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

// Every option of every command, as CLI11 holds them: for scripts, and for the fuzzer of the test
// suite, which tries hostile values on each.
void add_commands(nlohmann::json& list, const CLI::App& app, const std::string& path) {
  for (const CLI::App* c : app.get_subcommands({})) {
    const std::string name = path.empty() ? c->get_name() : path + " " + c->get_name();
    if (!c->get_subcommands({}).empty()) {
      add_commands(list, *c, name);
      continue;
    }
    nlohmann::json options = nlohmann::json::array();
    for (const CLI::Option* o : c->get_options()) {
      if (o->get_lnames() == std::vector<std::string>{"help"}) continue;
      nlohmann::json names = nlohmann::json::array();
      for (const auto& l : o->get_lnames()) names.push_back("--" + l);
      for (const auto& s : o->get_snames()) names.push_back("-" + s);
      options.push_back({{"name", o->get_name()},
                         {"names", names},
                         {"positional", o->get_positional()},
                         {"takes_value", o->get_items_expected_max() > 0},
                         {"repeatable", o->get_items_expected_max() > 1},
                         {"type", o->get_type_name()},
                         {"required", o->get_required()},
                         {"default", o->get_default_str()}});
    }
    list.push_back({{"command", name}, {"options", options}});
  }
}

void print_options(const CLI::App& root) {
  nlohmann::json list = nlohmann::json::array();
  add_commands(list, root, "");
  std::cout << nlohmann::json{{"commands", list}}.dump(2) << "\n";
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
  auto options = std::make_shared<bool>(false);
  cmd->add_flag("--options", *options,
                "every option of every command as one JSON object (names, type, whether it "
                "takes a value), for scripts");
  const CLI::App* root = &app;
  cmd->callback([root, words, options]() {
    if (*options) {
      if (!words->empty())
        throw CLI::ValidationError("--options", "lists every command: give no topic");
      return print_options(*root);
    }
    run_help(*root, *words);
  });
}

}  // namespace spinshear::apps
