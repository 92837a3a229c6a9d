//! The one list of a rail car's parameters.
//!
//! A car's suspension and inertia parameters appear in five places: the shorthand `car10`
//! vehicle and the `car10` and `articulated` units as written (all optional), the
//! [`Car10Fields`](crate::input::case::Car10Fields) they are read through, the checked
//! [`Car10Params`](crate::input::params::Car10Params) and
//! [`ArticulatedParams`](crate::input::params::ArticulatedParams), and their resolution
//! (default, range, the field named in an error). Each of those is written from the table
//! below, so a new car parameter is one line here, its default in `params/defaults.rs`, its
//! physics in `model/vehicle.rs` and its line in `docs/parameters.md`.
//!
//! [`car_table!`] hands the table to another macro: `car_table!(m!(context))` expands to
//! `m! { (context) shared [...] car10 [...] }`, each entry `name: check = DEFAULT, "doc";`.
//! `shared` are the parameters of a 10-DOF car and of an articulated set alike; `car10` those
//! of a 10-DOF car only (an articulated set's bogie centres are its pivots, its bogies
//! symmetric). `check` is the range of the resolved value: `positive` (> 0), `non_negative`
//! (≥ 0) or `ratio` (in (0, 1)); `DEFAULT` a constant of `params/defaults.rs`.

/// The car parameter table, handed to the macro `$then` after `$ctx` (see the module docs).
macro_rules! car_table {
    ($then:ident ! ($($ctx:tt)*)) => {
        $then! {
            ($($ctx)*)
            shared [
                body_mass_kg: positive = BODY_MASS_KG,
                    "Car body mass m₀ \\[kg\\], > 0. Default 41 750 kg.";
                body_pitch_inertia_kg_m2: positive = BODY_PITCH_INERTIA_KG_M2,
                    "Car body pitch inertia I₀ \\[kg·m²\\], > 0. Default 2.08e6 kg·m².";
                bogie_mass_kg: positive = BOGIE_MASS_KG,
                    "Bogie mass m₁ = m₂ \\[kg\\], > 0. Default 3 040 kg.";
                bogie_pitch_inertia_kg_m2: positive = BOGIE_PITCH_INERTIA_KG_M2,
                    "Bogie pitch inertia I₁ = I₂ \\[kg·m²\\], > 0. Default 3 930 kg·m².";
                wheelset_mass_kg: non_negative = WHEELSET_MASS_KG,
                    "Wheelset mass m_w \\[kg\\], ≥ 0. Default 1 780 kg.";
                secondary_stiffness_n_m: positive = SECONDARY_STIFFNESS_N_M,
                    "Secondary (body–bogie) stiffness \\[N/m\\], > 0, per bogie of a car and \
                     per body–bogie connection of an articulated set (an inner bogie has two). \
                     Default 530 kN/m.";
                secondary_damping_n_s_m: non_negative = SECONDARY_DAMPING_N_S_M,
                    "Secondary damping \\[N·s/m\\], ≥ 0, counted as the secondary stiffness. \
                     Default 90.2 kN·s/m.";
                primary_stiffness_n_m: positive = PRIMARY_STIFFNESS_N_M,
                    "Primary (bogie–wheelset) stiffness per axle \\[N/m\\], > 0. Default \
                     1 180 kN/m.";
                primary_damping_n_s_m: non_negative = PRIMARY_DAMPING_N_S_M,
                    "Primary damping per axle \\[N·s/m\\], ≥ 0. Default 39.2 kN·s/m.";
                axle_spacing_m: positive = AXLE_SPACING_M,
                    "Axle spacing in a bogie l₁ = l₂ \\[m\\], > 0. Default 2.5 m.";
                body_cg_ratio: ratio = BODY_CG_RATIO,
                    "a₀ in (0, 1): from the front bogie centre (pivot) to the body's centre of \
                     gravity, over the bogie distance (pivot spacing). Default 0.5.";
            ]
            car10 [
                bogie_distance_m: positive = BOGIE_DISTANCE_M,
                    "Distance between the bogie centres l₀ \\[m\\], > 0. Default 17.5 m.";
                bogie_cg_ratio: ratio = BOGIE_CG_RATIO,
                    "a₁ = a₂ in (0, 1): from the front axle to the bogie's centre of gravity, \
                     over l₁. Default 0.5.";
            ]
        }
    };
}

pub(crate) use car_table;
