#include "io/cli/cli.hpp"

int main(int argc, char** argv) { return relrad::run_cli(argc, argv); }
