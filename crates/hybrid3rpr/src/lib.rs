//! # hybrid3rpr
//!
//! The planar 3-RPR compliant wrist and hybrid force/position control (seed 002), on top of
//! [`screw_core::planar`]. Planar twists `[δr_ox, δr_oy, δφ]`, wrenches `[f_x, f_y, m_O]`.
