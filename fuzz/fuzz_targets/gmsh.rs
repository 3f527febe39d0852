//! The Gmsh mesh reader behind a user's shell model (`model = "NAME.msh"`): any bytes are read
//! into a structure or refused with a message naming the line — no panic, no hang, no
//! allocation a count in the file asks for beyond what its text holds.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let roles = brash_fem::gmsh::GroupRoles {
            sections: [(
                "plate".to_string(),
                brash_fem::gmsh::GroupSection {
                    thickness_m: 0.3,
                    young_pa: 7e7,
                    poisson: 0.3,
                    density_kg_m3: 0.0,
                },
            )]
            .into(),
            fixed: vec!["clamped".into()],
        };
        match brash_fem::gmsh::read("fuzz.msh", text, &roles) {
            Ok(s) => assert!(s.shells.len() <= data.len()),
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
});
