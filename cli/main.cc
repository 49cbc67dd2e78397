// bopeval: score 6D pose estimates exactly like bop_toolkit (subcommands: cli/command.h).
#include <string>
#include <vector>

#include "cli/command.h"

int main(int argc, char** argv) {
  return bopeval::BopevalMain(std::vector<std::string>(argv + 1, argv + argc));
}
