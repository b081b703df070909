pub mod plot;
pub mod user_system;
