# The command-line tests' base case (source it): `stack_case DIR` writes DIR/case.toml, a
# frictionless parallel stack of 2 um platelets in 1 mM NaCl, four stages from 10 kPa to
# 10 MPa on the damped dynamics, with tolerances its theory checks need (0.5 %). Its stages'
# quadrature-error estimate is against 256 panels, not the pieces' default 4096: at 4096 it
# was a third of every run (perf). The tests edit it with sed for what each checks.
stack_case() {
  mkdir -p "$1"
  cat > "$1/case.toml" <<TOML
[clay]
length_distribution = "fixed"
length_nm = 2000
[fluid]
electrolyte = "NaCl"
concentration_mol_per_l = 1e-3
[contact]
normal_stiffness_pa = 1e5
friction = 0.0
[sample]
generation = "stack"
[loading]
stages_kpa = [10, 100, 1000, 10000]
[numerics]
inertial_number = 20
servo_band = 0.1
servo_tolerance = 0.002
max_unbalanced_force_ratio = 1e-3
max_kinetic_energy_ratio = 1e-9
min_steps_per_stage = 500
check_every = 250
max_steps_per_stage = 40000
solver = "dynamics"
quadrature_reference_panels = 256
[output]
pictures = "none"
plots = false
TOML
}
