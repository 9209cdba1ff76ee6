//! Scenes compiled into the library; the same files ship in `scenes/`.

/// (name, TOML text) of every built-in scene.
#[rustfmt::skip]
pub const BUILTIN_SCENES: &[(&str, &str)] = &[
    ("hydrostatic_2d", include_str!("../../scenes/hydrostatic_2d.toml")),
    ("hydrostatic_3d", include_str!("../../scenes/hydrostatic_3d.toml")),
    ("dam_break_2d", include_str!("../../scenes/dam_break_2d.toml")),
    ("dam_break_3d", include_str!("../../scenes/dam_break_3d.toml")),
    ("surf_flow_2d", include_str!("../../scenes/surf_flow_2d.toml")),
    ("surf_flow_3d", include_str!("../../scenes/surf_flow_3d.toml")),
    ("surf_board_2d", include_str!("../../scenes/surf_board_2d.toml")),
    ("surf_board_2d_stable", include_str!("../../scenes/surf_board_2d_stable.toml")),
    ("surf_board_3d", include_str!("../../scenes/surf_board_3d.toml")),
    ("surf_board_3d_coarse", include_str!("../../scenes/surf_board_3d_coarse.toml")),
    ("floating_board_2d", include_str!("../../scenes/floating_board_2d.toml")),
    ("floating_board_2d_small", include_str!("../../scenes/floating_board_2d_small.toml")),
    ("elliptical_drop_2d", include_str!("../../scenes/elliptical_drop_2d.toml")),
    ("sheet_wave_2d", include_str!("../../scenes/sheet_wave_2d.toml")),
    ("sheet_wave_3d_coarse", include_str!("../../scenes/sheet_wave_3d_coarse.toml")),
    ("sheet_wave_3d_steep", include_str!("../../scenes/sheet_wave_3d_steep.toml")),
    ("buchner_dam_break_2d", include_str!("../../scenes/buchner_dam_break_2d.toml")),
    ("floating_box_2d", include_str!("../../scenes/floating_box_2d.toml")),
];

pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN_SCENES.iter().map(|(n, _)| *n).collect()
}

pub fn builtin_scene_toml(name: &str) -> Option<&'static str> {
    BUILTIN_SCENES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
}
