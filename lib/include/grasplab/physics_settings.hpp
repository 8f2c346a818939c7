// Physics settings of a GraspLab world. Every number that shapes the simulation lives here with
// its documented default; experiment descriptors override them (data, not code).
#pragma once

#include <array>

namespace grasplab {

struct PhysicsSettings {
  // --- Integration
  double time_step_s = 0.001;                       // s; 1 kHz (thin objects tunnel at 240 Hz); a study's divides the 2 ms control period
  std::array<double, 3> gravity_mps2{0.0, 0.0, -9.81};  // m/s^2, world frame

  // --- Constraint solver (btMultiBodyConstraintSolver, sequential impulses)
  int solver_iterations = 50;                // iterations per step
  double solver_residual_threshold = 1e-7;   // stop early once the least-squares residual is below
  // Successive over-relaxation of the contact rows (Bullet's m_sor): each row's impulse update is
  // scaled by it. Converged, the solution is the same for any value in (0, 2); at the iteration
  // cap it is not. 1: plain projected Gauss-Seidel, as GraspLab has always simulated.
  double solver_relaxation = 1.0;
  double joint_erp = 0.2;                    // error reduction for joint limits and couplings
  double contact_erp = 0.08;                 // error reduction for contact penetration (erp2)
  double friction_erp = 0.2;                 // error reduction for friction anchors
  // Friction anchors on soft contacts (Bullet's CF_HAS_FRICTION_ANCHOR on the colliders of
  // links whose material has a contact stiffness: the rubber pads). A pad contact whose friction
  // stays inside its cone then keeps its place on both bodies from step to step, and its friction
  // rows also correct the slip accumulated between them (friction_erp per step), so a sticking
  // pad sticks instead of creeping at the solver's iteration cap. Default since 2026-12-24
  // (docs/findings.md, "Session 31"; Table I with 100 trials per object 229 of 300 against 215
  // without, a held object turns in the grip a third to a half less). With it, sticking tips on
  // the table leave the gauges under the strain threshold at a 6 N landing push, so the landing's
  // default F_t is 10 N (compliant_landing 1.1.0). false: velocity-level friction only (Bullet's
  // default; GraspLab's until 2026-12-24). (On every collider, rigid ones too, an object resting
  // on the table crept off it: not offered.)
  bool soft_contact_friction_anchors = true;
  double linear_slop_m = 1e-5;               // m; penetration allowed before correction
  // Fraction of each contact's last impulse that starts the next step's solve (Bullet's
  // warm starting, applied to multibody contacts too). 0: every solve starts from zero, as
  // GraspLab has always simulated (until 2026-12-16 this field was 0.1 but reached only rigid
  // bodies, of which GraspLab has none). 0.85 (Bullet's default) leaves the carry's solves at
  // the 50-iteration cap all the same (BENCHMARKS.md) and moves outcomes.
  double warmstarting_factor = 0.0;

  // --- Collision
  double collision_margin_m = 0.001;         // m; shapes are shrunk by it so outer sizes hold
  // A mesh part's collision hull keeps at most this many vertices (UrdfLoadOptions): a scanned
  // mesh's hull is resampled to its extreme points in this many directions, since every contact
  // query scans a hull's vertices (a 20,200-vertex egg scan: 58,082 shrunk hull vertices uncapped,
  // 256 within 0.4 mm of its 2.2 cm radius). The shipped meshes have at most 128.
  int max_hull_vertices = 256;
  int convex_multipoint_iterations = 3;      // perturbation iterations for multi-point contact
  int convex_multipoint_min_points = 3;      // (box and cylinder faces get several points)
  // The same threshold for an implicit cylinder or capsule against a box (an object lying on a
  // table top, a finger link on it).
  // Perturbing a resting cylinder's contact for more points drives it to roll by itself (Bullet
  // 3.24: a Maglite turned 0.3 rad on the table rolled 0.27 m in 3 s with 3; with 2, one of 72
  // pose/yaw cases still rolled). With 1 the pair is perturbed only while it has no point yet
  // (a first touch), and none of 72 cases moves.
  int cylinder_box_multipoint_min_points = 1;
  // Perturbation iterations for a convex pair in which either side has a contact stiffness (a
  // soft rubber pad, assets/materials.toml). Bullet applies the stiffness at each manifold point,
  // so perturbed extra points stiffen a pad by their count (one to four, with the geometry). 0
  // keeps one point per pad contact (the pad as stiff as its material says, its patch's twist
  // resistance the material's spinning friction) and runs Table I 2.1x faster; measured and not
  // adopted as the default on 2026-12-17 (session 18): with it 4 of the 8 release test placements
  // and the shovel's envelop fail (BENCHMARKS.md). The default, 3, is what every pair gets.
  int soft_contact_multipoint_iterations = 3;
  // URDF has no capsule, so a capsule is written as a cylinder with a sphere of its radius centred
  // on each end face (the finger links, scripts/gen_assets.py). How the world collides such a
  // triple of one link:
  //   Parts: as the three shapes (GraspLab's geometry until 2026-12-24, session 33). Their
  //     union is the capsule, but the cylinder's flat end faces lie inside the end spheres, and
  //     an object pressed into a sphere cap meets them: traced 2026-12-24, a screwdriver's 3 mm
  //     shaft sunk 7 mm into a finger's inner-link end cap, held against that face by the outer
  //     link (50-60 N each side) and carried off by that one finger (docs/findings.md, "Session
  //     33": 13 of the screwdriver's 33 failures in Table I's 300 trials show it).
  //   Fused: one exact capsule (btCapsuleShapeZ, the same surface to 1 um). A pad contact then
  //     has one manifold (up to four points) instead of one per part it touches, and Bullet
  //     applies a pad's stiffness per point: the pads are softer and hold with fewer points, and
  //     Table I falls (the Maglite 62 of 100 against 97, measured 2026-12-24).
  //   FusedOnRigidLinks (the default since 2026-12-24): fused where the link has no contact
  //     stiffness (the fingers' aluminium inner links, where the shaft was caught), in parts on
  //     the soft pads, whose per-point stiffness keeps the behaviour every pad study measured.
  //     Table I 225 of 300 against 230 with parts (paired +14 / -19), no finger above 70 N.
  // Every other consumer of the model (the planner, inspect, mass properties) sees the three
  // primitives, whose union is the capsule.
  enum class CapsuleColliders { Parts, FusedOnRigidLinks, Fused };
  CapsuleColliders capsule_colliders = CapsuleColliders::FusedOnRigidLinks;

  // --- Bodies
  double linear_damping = 0.0;               // 1/s; btMultiBody default 0.04 replaced on purpose
  double angular_damping = 0.0;              // 1/s
  double max_joint_velocity_radps = 100.0;   // rad/s (or m/s); Bullet's coordinate clamp
  bool allow_sleeping = false;               // resting bodies keep being simulated

  // --- Joint limits and mimic couplings (constraints inside one robot)
  // N m (or N); most a joint limit may push. Large, so a limit is a rigid stop: Bullet's limit
  // constraint does not push a violated limit back, so whatever it lets through stays.
  double joint_limit_max_torque_nm = 1e5;
  double mimic_max_torque_nm = 100.0;         // N m (or N); most a mimic coupling may transmit
};

}  // namespace grasplab
