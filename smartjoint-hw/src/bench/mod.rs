//! The bench: the real-time loop that runs a joint controller against a
//! current source and an angle sensor, with safe shutdown on every way out.

mod guard;
pub mod io;
pub mod realtime;

pub use io::{AngleSensor, CurrentSource, EmtChainReader, EmtJoint};
pub use realtime::{run, DeadlinePolicy, Ending, Failure, LoopConfig, LoopReport, LOG_HEADER};
