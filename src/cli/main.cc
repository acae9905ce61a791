// quadtune: tunes and certifies DOB-DSC quadrotor controller gains. See README.md.
#include <iostream>

#include "cli/cli.h"

int main(int argc, char** argv) { return quadtune::cli::RunCli(argc, argv, std::cout, std::cerr); }
