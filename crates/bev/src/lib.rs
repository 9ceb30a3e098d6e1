//! PRIBOOT's bird's-eye view (BEV).
