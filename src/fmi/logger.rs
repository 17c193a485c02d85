//! Logging through the importer's callback, without heap allocation (messages are
//! formatted into a stack buffer, so models may log from `doStep`).

use std::ffi::{CStr, c_char};
use std::fmt::{self, Write};

use super::fmi2_types::{fmi2CallbackLogger, fmi2ComponentEnvironment};
use super::fmi3_types::{fmi3InstanceEnvironment, fmi3LogMessageCallback};

use super::status::Status;

/// Log categories declared in every model description.
pub const CATEGORIES: &[(&str, &str)] = &[
    (
        "logStatusWarning",
        "Warnings: a value clamped, a limit exceeded",
    ),
    (
        "logStatusDiscard",
        "A step or call whose result was discarded",
    ),
    (
        "logStatusError",
        "Errors: invalid arguments, calls in the wrong state, invalid parameters",
    ),
    ("logStatusFatal", "Fatal errors: internal failures"),
    ("logEvents", "Information on state changes of the instance"),
];

pub fn category_of(status: Status) -> usize {
    match status {
        Status::Ok => 4,
        Status::Warning => 0,
        Status::Discard => 1,
        Status::Error => 2,
        Status::Fatal => 3,
    }
}

/// The importer's callback of either FMI version.
#[derive(Clone, Copy)]
pub enum Callback {
    None,
    Fmi2 {
        logger: fmi2CallbackLogger,
        env: fmi2ComponentEnvironment,
    },
    Fmi3 {
        logger: fmi3LogMessageCallback,
        env: fmi3InstanceEnvironment,
    },
}

/// A fixed-size message buffer; longer messages are truncated (never split in a UTF-8
/// character) and always NUL-terminated.
pub struct MessageBuffer {
    buf: [u8; 1024],
    len: usize,
}

impl MessageBuffer {
    pub fn new() -> Self {
        MessageBuffer {
            buf: [0; 1024],
            len: 0,
        }
    }

    pub fn as_str(&self) -> &str {
        // the writer only stores whole UTF-8 characters
        std::str::from_utf8(&self.buf[..self.len]).unwrap_or("(message lost)")
    }

    pub fn as_cstr(&mut self) -> &CStr {
        self.buf[self.len] = 0;
        // The writer never stores NUL bytes before `len` and we just wrote one at `len`.
        CStr::from_bytes_until_nul(&self.buf[..=self.len]).unwrap_or(c"(message lost)")
    }
}

impl Default for MessageBuffer {
    fn default() -> Self {
        Self::new()
    }
}

impl Write for MessageBuffer {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let room = self.buf.len() - 1 - self.len;
        let mut take = s.len().min(room);
        while !s.is_char_boundary(take) {
            take -= 1;
        }
        for (dst, b) in self.buf[self.len..self.len + take]
            .iter_mut()
            .zip(s.as_bytes())
        {
            *dst = if *b == 0 { b'?' } else { *b };
        }
        self.len += take;
        Ok(())
    }
}

/// Per-instance logging state.
pub struct Logger {
    pub callback: Callback,
    pub instance_name: std::ffi::CString,
    pub debug_logging: bool,
    /// Categories enabled by `SetDebugLogging`, by index in [`CATEGORIES`].
    pub enabled: [bool; 5],
    /// The text of the last Error or Fatal message, logged or not (it names the reason
    /// when the instance enters the Error state). Allocates on the error path only.
    pub last_error: std::cell::RefCell<String>,
}

impl Logger {
    pub fn new(callback: Callback, instance_name: std::ffi::CString, logging_on: bool) -> Self {
        Logger {
            callback,
            instance_name,
            debug_logging: logging_on,
            enabled: [true; 5],
            last_error: std::cell::RefCell::new(String::new()),
        }
    }

    /// Warnings and worse are reported unless their category was switched off;
    /// information only with debug logging on.
    pub fn wants(&self, status: Status) -> bool {
        let cat = category_of(status);
        if status == Status::Ok {
            self.debug_logging && self.enabled[cat]
        } else {
            self.enabled[cat]
        }
    }

    pub fn log(&self, status: Status, args: fmt::Arguments<'_>) {
        let record = status >= Status::Error;
        let deliver = !matches!(self.callback, Callback::None) && self.wants(status);
        if !record && !deliver {
            return;
        }
        let mut msg = MessageBuffer::new();
        let _ = msg.write_fmt(args);
        if record && let Ok(mut last) = self.last_error.try_borrow_mut() {
            last.clear();
            last.push_str(msg.as_str());
        }
        if !deliver {
            return;
        }
        let category = category_cstr(category_of(status));
        let text = msg.as_cstr();
        match self.callback {
            Callback::None => {}
            Callback::Fmi2 {
                logger: Some(f),
                env,
            } => {
                // SAFETY: the importer gave us this printf-style callback at instantiation;
                // the message goes through "%s" so that a '%' in it is printed, not parsed.
                // All strings are NUL-terminated and outlive the call.
                unsafe {
                    f(
                        env,
                        self.instance_name.as_ptr(),
                        status as u32,
                        category.as_ptr(),
                        c"%s".as_ptr(),
                        text.as_ptr(),
                    )
                }
            }
            Callback::Fmi3 {
                logger: Some(f),
                env,
            } => {
                // SAFETY: callback and environment as given by the importer; the strings
                // are NUL-terminated and outlive the call.
                unsafe { f(env, status as u32, category.as_ptr(), text.as_ptr()) }
            }
            _ => {}
        }
    }
}

fn category_cstr(i: usize) -> &'static CStr {
    [
        c"logStatusWarning",
        c"logStatusDiscard",
        c"logStatusError",
        c"logStatusFatal",
        c"logEvents",
    ][i]
}

/// Reads a C string argument for messages and lookups; NULL gives `None`.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string.
pub unsafe fn opt_str<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-null, NUL-terminated per the caller's contract (FMI strings).
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffer_truncates_and_terminates() {
        let mut b = MessageBuffer::new();
        for _ in 0..200 {
            let _ = write!(b, "ééééé");
        }
        let s = b.as_cstr().to_str().unwrap();
        assert!(s.len() <= 1023 && s.starts_with("éé"));
        let mut b = MessageBuffer::new();
        let _ = write!(b, "a\0b %s");
        assert_eq!(b.as_cstr().to_str().unwrap(), "a?b %s");
    }
}
