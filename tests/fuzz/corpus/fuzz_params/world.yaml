# The world and the vehicle, described once for every process of a stack (planner, suspension,
# simulator). polibot-launch passes the same file to each of them (`world:` in the stack file), so
# the planner and the suspension estimator cannot use different gravity, soils or geometry.
# Installed as /etc/polibot/world.yaml (a conffile). Paths are relative to this file, then to the
# data folder (share/polibot). Numbers are inputs stated in the thesis (A. Ugenti, PhD thesis,
# Politecnico di Bari, 2024; tests check them against data/thesis-reference.json).
gravity_m_s2: 9.81                     # g: the simulated world and the thesis's field tests are on
                                       # Earth; a Mars deployment sets 3.721 here
geometry_file: polibot_geometry.yaml   # suspension linkage geometry (Fig. 3.13, App. A/B)
vehicle:
  mass_kg: 97.0                        # m, measured (section 4.2.4.1)
  cog_height_m: 0.165                  # h: CoG 100 mm below the hull frame (Table 4.6) + W3 radius 65 mm
  track_gauge_m: 0.615                 # B, between the track centres (section 4.2.4.1, derived)
  track_width_m: 0.127                 # b, track width (section 3.2.1)
  contact_length_m: 0.630              # first to last road wheel (section 4.2.3)
  sprocket_radius_m: 0.100             # R_N: sprocket W1, 200 mm diameter (section 3.2.1)
  gearbox_ratio: 30                    # τ, motor speed / sprocket speed (section 3.2.1)
# Soil table by material (terrain class), Bekker parameters for Eq. 3.76 (k_c in kN/m^(n+1),
# k_phi in kN/m^(n+2)). Used by the planner's cost c4 and the suspension's sinkage estimate.
soils:
  paved:
    rigid: true                        # no sinkage (paved road, bedrock)
  gravel:                              # stiff granular soil (DESIGN: no thesis value)
    n: 1.0
    k_c: 10.0
    k_phi: 5000.0
  sand:                                # loose regolith, thesis section 4.3 (Table 4.18 runs)
    n: 1.0
    k_c: 1.4
    k_phi: 820.0
