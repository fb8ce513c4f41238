# Polibot suspension geometry, one side (thesis Fig. 3.13, Appendix A/B). Shared by the
# analytical model (onboard/suspension) and the simulator (sim/). Read with
# polibot::suspension::load_geometry(); every key is required, unknown keys are errors.
#
# Figure A.1 is not in the thesis text, so d1..d15 and alpha1..alpha4 are RECONSTRUCTED
# (`polibot-suspension-model reconstruct` prints them from the design choices below):
#  - every stated dimension is used as stated (sources below);
#  - the loop closures of Eqs. B.1-B.8 are closed exactly at the MEASURED baseline configuration
#    of the real robot (Table 4.7, "Real robot"): flat ground Z = 0, X_CP3 = 0, all four road
#    wheels touching, W3-W6 distance 630 mm; the idler offset d12 closes L_track = 2026 mm;
#  - the spring levers d7, d8, d10 are solved so that, at that configuration, the model's own
#    equilibrium forces give the spring lengths of Eq. 3.38 (Table 4.6 springs, k = 12 N/mm);
#  - the remaining free numbers are DESIGN choices: hinge depths, FSA hinge position, spring
#    mounts, alpha2/alpha3, idler radius, bogie load share 0.528 and pretension 45.4 N. They were
#    picked by a seeded search over plausible link shapes scoring the thesis model's own
#    section 4.2.2 statements (+20 % mass -> about -0.5 deg pitch; track tension ~0 at +65 % mass;
#    shorter track / longer FSA unload W6) and section 4.2.3 (4 wheels and positive tension over a
#    65 mm step under W3). Only Table 4.7 and these text statements were used; Tables 4.8-4.9
#    are held out for validation.
# Frame of these numbers (the thesis frame, Fig. 3.12/3.13): X along the ground from the front
# road wheel W3 towards the rear W6 (i.e. rearward), Z up, origin under W3 (X_CP3 = 0).
# Body offsets are measured in the subframe (SF) frame: origin A (sprocket W1 centre),
# axes rotated by the pitch theta. Angles theta1..theta4 are absolute (global frame).
# Units: mm and degrees in this file; the loader converts to m and rad.

dimensions_mm:
  d1: 145.400   # DESIGN: A->B along SF x (S3 upper mount B, ahead of A)
  d2: 77.100    # RECONSTRUCTED: d1+d2 = 222.5 mm, FSA hinge D ahead of A (DESIGN)
  d3: 24.300    # DESIGN: depth of the upper spring mounts B, C below A
  d4: 102.100   # RECONSTRUCTED: d3+d4 = 126.4 mm, depth of the swing-arm hinges D, E below A (DESIGN)
  d5: 52.300    # RECONSTRUCTED: d3+d4+d5 = 178.7 mm, bogie hinge F depth below A (DESIGN)
  d6: 128.791   # RECONSTRUCTED: bogie arm F->K = F->I; closes Z_I = r5 (B.7) and, with alpha1, Z_K = r4 (B.6)
  d7: 107.855   # RECONSTRUCTED: F->H = F->J, S1 lever; solved so L1 = Eq. 3.38 at the baseline
  d8: 85.975    # RECONSTRUCTED: E->L, S2 lever on RSA; solved so L2 (B.10) = Eq. 3.38 at the baseline
  d9: 377.355   # RECONSTRUCTED: E->M, RSA length; closes Z_M = r6 and X_M - X_P = 630 mm (B.4/B.8)
  d10: 29.983    # RECONSTRUCTED: D->N, S3 lever on FSA; solved so L3 (B.11) = Eq. 3.38 at the baseline
  d11: 198.0     # STATED: FSA length, Table 4.6 (adjustable by the tension unit; model input)
  d12: 24.599    # RECONSTRUCTED: S->O along D->S (ASSUMED: the idler W2 centre O = D + (d11+d12) u(theta4+alpha3),
                 #   so the tension screw moves the idler); closes L_track = 2026 mm (B.24)
  d13: 98.817    # RECONSTRUCTED: S->P (W3 centre); with alpha4 closes X_P = 0, Z_P = r3 (B.1/B.5)
  d14: 63.900    # DESIGN: A->C along SF x (S2 upper mount C behind A; negative would be forward)
  d15: -106.056  # RECONSTRUCTED: d14+d15 = -42.156 mm: RSA hinge E is 42 mm AHEAD of A; closes B.4/B.8 with d9

angles_deg:
  alpha1: 80.1   # RECONSTRUCTED: bogie arm angle; Eqs. B.6/B.7 with equal wheel heights give
                 #   theta2 + alpha1 = 180 - theta1 -> 80.1 deg at BOTH Table 4.7 configurations
  alpha2: 28.2   # DESIGN: S2 lever E->L direction offset from the RSA E->M direction
  alpha3: 57.7   # DESIGN: FSA D->S direction offset from D->N (places idler W2 ahead of and above W3)
  alpha4: 39.551  # RECONSTRUCTED: FSA bend at S; with d13 closes X_P = 0, Z_P = r3

wheel_radius_mm:
  r1: 100.0      # STATED: sprocket W1, diameter 200 mm (section 3.2.1)
  r2: 39.9       # DESIGN (not stated): idler W2
  r3: 65.0       # STATED: road wheel W3, 65 mm (section 4.2.3)
  r4: 65.0       # ASSUMED equal to W3 (not stated)
  r5: 65.0       # ASSUMED equal to W3 (not stated)
  r6: 65.0       # ASSUMED equal to W3 (not stated)

springs:          # Table 4.6 (L_max, preload); stiffness from Fig. 3.17 / section 4.2.4.2 (12 N/mm)
  S1:             # middle bogie spring, between H (BRA) and J (BFA)
    l_max_mm: 150.0
    preload_n: 60.0
    stiffness_n_per_mm: 12.0
  S2:             # rear spring, between C (SF) and L (RSA)
    l_max_mm: 150.0
    preload_n: 0.0
    stiffness_n_per_mm: 12.0
  S3:             # front spring, between B (SF) and N (FSA)
    l_max_mm: 130.0
    preload_n: 120.0
    stiffness_n_per_mm: 12.0

mass_kg: 96.2                  # STATED: Table 4.6 (analytical model mass; each side carries half)
cog_mm: {x: 50.0, z: -100.0}   # STATED: Table 4.6, (X_G^v, Z_G^v) in vehicle (SF) coordinates from A
track_length_mm: 2026.0        # STATED: L_nom, Table 4.6
first_to_last_road_wheel_mm: 630.0  # STATED: section 4.2.3 (W3-W6 centre distance on flat ground)
track_width_mm: 127.0          # STATED: section 3.2.1 (contact patch width b for Eq. 3.76)
track_gauge_mm: 615.0          # DERIVED: section 4.2.4.1 (y_G = 8 mm is 1.3 % of the gauge), B of Eq. 3.74
gravity_m_s2: 9.81

# Calibration point (used by the loader's consistency check and as the solver's first guess):
# the measured baseline of Table 4.7 and the track pretension chosen for the reconstruction.
calibration:
  x_a_mm: 303.9
  z_a_mm: 309.4
  theta_deg: 4.02
  theta1_deg: 59.1
  theta2_deg: 40.8
  theta3_deg: 72.2
  theta4_deg: 53.5
  pretension_n: 45.4           # DESIGN: track tension at the calibration point (see header)
  tolerance_mm: 0.5            # closure tolerance checked by the loader (geometry vs stated dims)
