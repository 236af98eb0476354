//! The guard that switches both outputs off on every way out of the loop.

use super::io::CurrentSource;
use std::io::Write;

/// Switches the source off when dropped, including while a panic unwinds.
pub(crate) struct SafeOff<'a, S: CurrentSource> {
    pub(crate) source: &'a mut S,
    pub(crate) confirmed: Option<Result<(), String>>,
}

impl<S: CurrentSource> SafeOff<'_, S> {
    pub(crate) fn shut_down(&mut self) -> Result<(), String> {
        if self.confirmed.is_none() {
            self.confirmed = Some(self.source.all_off().map_err(|e| e.to_string()));
        }
        self.confirmed.clone().unwrap_or(Ok(()))
    }
}

impl<S: CurrentSource> Drop for SafeOff<'_, S> {
    fn drop(&mut self) {
        // Only a panic unwinding past `run` gets here without a shutdown; the
        // normal path reports its own result once, in the `LoopReport`.
        if self.confirmed.is_none() {
            if let Err(e) = self.shut_down() {
                let _ = writeln!(
                    std::io::stderr(),
                    "DANGER: could not confirm both outputs off: {e}"
                );
            }
        }
    }
}
