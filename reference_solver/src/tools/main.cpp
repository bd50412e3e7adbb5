// dem2d command line: run, check, pack, bench-step, local-solve, --version.
#include "cli.hpp"

int main(int argc, char** argv) { return dem2d::cli_main(argc, argv); }
