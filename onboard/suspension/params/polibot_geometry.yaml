# Polibot suspension geometry, one side (thesis Fig. 3.13, Appendix A/B). Shared by the
# analytical model (onboard/suspension) and the simulator (sim/). Read with
# polibot::suspension::load_geometry(); every key is required, unknown keys are errors.
#
# Figure A.1 is not in the thesis text, so d1..d15 and alpha1..alpha4 are RECONSTRUCTED:
#  - every stated dimension is used as stated (sources below);
#  - the kinematic chains of Eqs. B.1-B.8 are closed exactly at the MEASURED baseline
#    configuration of the real robot (Table 4.7, column "Real robot"): flat ground Z = 0,
#    X_CP3 = 0, all four road wheels touching, W3-W6 distance 630 mm, track length 2026 mm;
#  - the spring attachments (d7, d8, d10) are solved so that, at that configuration, the
#    equilibrium forces of the model give the spring lengths of Eq. 3.38 (Table 4.6 springs);
#  - the remaining free choices are design choices (marked DESIGN) picked for plausible link
#    shapes. Only Table 4.7 was used; Tables 4.8-4.9 are held out for validation.
# The reconstruction script is tools/suspension_model/reconstruct_geometry.py.
#
# Frame of these numbers (the thesis frame, Fig. 3.12/3.13): X along the ground from the front
# road wheel W3 towards the rear W6 (i.e. rearward), Z up, origin under W3 (X_CP3 = 0).
# Body offsets are measured in the subframe (SF) frame: origin A (sprocket W1 centre),
# axes rotated by the pitch theta. Angles theta1..theta4 are absolute (global frame).
# Units: mm and degrees in this file; the loader converts to m and rad.

dimensions_mm:
  d1: 40.0       # DESIGN: A->B along SF x (S3 upper mount B is d1 ahead of A); sets the S3 lever
  d2: 20.0       # RECONSTRUCTED: d1+d2 = 60 mm (DESIGN choice of FSA hinge D 60 mm ahead of A)
  d3: 40.0       # DESIGN: A->B and A->C depth (upper spring mounts 40 mm below the sprocket centre)
  d4: 110.0      # RECONSTRUCTED: d3+d4 = 150 mm, depth of the swing-arm hinges D, E below A (DESIGN)
  d5: 13.291     # RECONSTRUCTED: d3+d4+d5 = 163.291 mm, bogie hinge F depth; with d6 it is the
                 #   unique solution of Eq. B.7 (Z_I = r5) at both Table 4.7 configurations
  d6: 158.723    # RECONSTRUCTED: bogie arm length F->K = F->I (Eqs. B.2/B.3/B.6/B.7), see d5
  d7: 105.817    # RECONSTRUCTED: F->H = F->J, S1 lever; solved so L1 (B.9) = Eq. 3.38 at baseline
  d8: 81.339     # RECONSTRUCTED: E->L, S2 lever on RSA; solved so L2 (B.10) = Eq. 3.38 at baseline
  d9: 313.862    # RECONSTRUCTED: E->M, RSA length; closes Z_M = r6 and X_M - X_P = 630 mm (B.4/B.8)
  d10: 55.594    # RECONSTRUCTED: D->N, S3 lever on FSA; solved so L3 (B.11) = Eq. 3.38 at baseline
  d11: 198.0     # STATED: FSA length, Table 4.6 (adjustable by the tension unit; model input)
  d12: 164.014   # RECONSTRUCTED: S->O along D->S (idler W2 centre O = D + (d11+d12) u(theta4+alpha3),
                 #   an assumption: the idler moves with the tension screw); closes L_track = 2026 mm
  d13: 91.803    # RECONSTRUCTED: S->P (W3 centre); with alpha4 closes X_P = 0, Z_P = r3 (B.1/B.5)
  d14: -60.0     # DESIGN: A->C along SF x (S2 upper mount C is 60 mm AHEAD of A: negative = forward)
  d15: 76.789    # RECONSTRUCTED: d14+d15 = 16.789 mm, RSA hinge E behind A; closes B.4/B.8 with d9

angles_deg:
  alpha1: 80.1   # RECONSTRUCTED: bogie arm angle; Eqs. B.6/B.7 with equal wheel heights give
                 #   theta2 + alpha1 = 180 - theta1 -> 80.1 deg at BOTH Table 4.7 configurations
  alpha2: 100.0  # DESIGN: S2 lever E->L direction offset from the RSA E->M direction
  alpha3: 42.0   # DESIGN: FSA D->S direction offset from D->N (places idler W2 ahead of and above W3)
  alpha4: 134.261  # RECONSTRUCTED: FSA bend at S; with d13 closes X_P = 0, Z_P = r3

wheel_radius_mm:
  r1: 100.0      # STATED: sprocket W1, diameter 200 mm (section 3.2.1)
  r2: 50.0       # ASSUMED: idler W2 (not stated)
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
  pretension_n: 150.0          # DESIGN: initial track tension of the multibody model (section 4.2.4.2)
  tolerance_mm: 0.5            # closure tolerance checked by the loader (geometry vs stated dims)
