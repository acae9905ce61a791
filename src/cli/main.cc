// quadtune: tunes and certifies DOB-DSC quadrotor controller gains. See README.md.
#include <iostream>

#include "cli/cli.h"
#include "cluster/cluster.h"

int main(int argc, char** argv) {
  // First: under mpirun/srun (a build with QUADTUNE_MPI) this joins the job; else nothing.
  const quadtune::cluster::Session job(&argc, &argv);
  return quadtune::cli::RunCli(argc, argv, std::cout, std::cerr);
}
