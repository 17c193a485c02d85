//! The rig's load drive between the load motor and the rack, which two blocks describe:
//! EpsPlant moves the rack through it (paper eq 22), and the HardwareAdapter reads the rack
//! position from the load-motor encoder through it. Declared once here, so that the two
//! blocks' parameters are the same variable (name, default, range, unit).

use super::contract::Var;
use super::contract::units::M_PER_REV;

/// The belt between load motor and screw (θl = Nl θs).
pub const BELT_RATIO: Var =
    Var::parameter("beltRatio", 3.0, "Belt reduction ratio Nl (θl = Nl θs)").range(0.1, 100.0);

/// The ball screw's lead: rack travel per screw revolution.
pub const SCREW_LEAD: Var = Var::parameter("screwLead", 0.005, "Ball-screw lead p")
    .unit(&M_PER_REV)
    .display("mm/rev")
    .range(1e-4, 0.1);
