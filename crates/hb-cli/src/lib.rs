pub mod user_system;
