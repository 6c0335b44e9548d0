// Makes LAMMPS' Domain::minimum_image a no-op, valid ONLY for a scene in which no pair distance
// can wrap: x and y shrink-wrapped (not periodic), every atom at z = 0 in the one periodic
// direction (2D). Why: PairTlsph::ComputeForces wraps dx0 before assigning it, and the periodic
// z check aborts on the stale values ("Atoms have moved too far apart").
#include <string>
namespace LAMMPS_NS {
class Domain {
 public:
  void minimum_image(const std::string &, int, double &, double &, double &) const;
};
void Domain::minimum_image(const std::string &, int, double &, double &, double &) const {}
}  // namespace LAMMPS_NS
