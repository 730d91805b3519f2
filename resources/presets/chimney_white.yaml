# Chimney preset "white": a smooth white cylinder, 1.8 m radius and 6 m high, without
# relief or texture: the target of the vignetting tests.
#
# flue embeds this file at build time: `flue simulate --preset white` and
# flue::sim::PresetParams("white") read that copy, not this file. Every field is
# required (the masonry's are read but not drawn on a plain white wall). Chimney frame:
# z up along the axis from the floor, theta counter-clockwise from +x seen from above
# (simulation/chimney.h).

shape: cone             # base shape: octagon (eight flat panels, panel i faces theta = i * 45 deg) or cone (round)
inradius_bottom_m: 1.8  # radius of the shape's inscribed circle at z = 0, m
inradius_top_m: 1.8     # radius of the inscribed circle at z = full_height_m, m (linear in between)
full_height_m: 6.0      # height of the whole chimney, m
z_min_m: 0.0            # bottom of the simulated section, m
z_max_m: 6.0            # top of the simulated section, m
ovality: 0.0            # relative amplitude of the radius's cos(2 (theta - ovality_angle_rad)), unitless (0: none)
ovality_angle_rad: 0.0  # direction of the widest diameter, rad counter-clockwise from +x
masonry: brick          # wall: stonework (stones laid per panel) or brick (running bond)
element_w_m: 0.25       # width of one stone or brick without its joint, m
element_h_m: 0.065      # height of one stone or brick without its joint, m
joint_m: 0.01           # width of the mortar joints, m
joint_depth_m: 0.008    # how far the joints lie back from the bricks' faces, m
soot: false             # soot darkening the wall, more of it higher up: true or false
ladder_theta_deg: null  # steel ladder on the wall at this angle, degrees counter-clockwise from +x (null: none)
rusty_panel: null       # octagon panel (0 to 7) of rusty sheet metal instead of stones (null: none)
door_panel: null        # octagon panel (0 to 7) with the entry door (null: none)
plain_white: true       # a flat white wall without relief (a target for vignetting tests): true or false
grain: 0.36             # fine albedo texture in 2 mm cells, amplitude relative to the albedo, unitless
