//! Reading a file a user names, with a bound on its size: `/dev/zero` or a mistyped multi-gigabyte file is refused
//! with its bound instead of being read until memory runs out.

use std::fs::File;
use std::io::Read as _;
use std::path::Path;

use crate::ClientError;

/// The most bytes [`read_bounded`] reads: 64 MiB. Every file the client is given (a world, a behaviours file, a
/// controller, a checkpoint) is a few kilobytes to a few megabytes, so this is far above any real one and far
/// below what would exhaust a machine.
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// Reads the UTF-8 text of the file at `path`, `what` it is said as in the error (`"a world file"`), reading at
/// most [`MAX_FILE_BYTES`].
///
/// A regular file larger than the bound is refused before it is read; anything else (a device such as `/dev/zero`,
/// a pipe) is read only up to one byte past the bound, so it cannot be read forever.
///
/// # Errors
///
/// [`ClientError::TooLarge`] if the file holds more than [`MAX_FILE_BYTES`], [`ClientError::Io`] if it cannot be
/// opened or read, or is not UTF-8.
pub fn read_bounded(path: &Path, what: &'static str) -> Result<String, ClientError> {
    let too_large = || ClientError::TooLarge {
        path: path.to_owned(),
        what,
        limit_mib: MAX_FILE_BYTES >> 20,
    };
    let file = File::open(path).map_err(|error| ClientError::io(path, error))?;
    let metadata = file
        .metadata()
        .map_err(|error| ClientError::io(path, error))?;
    if metadata.is_file() && metadata.len() > MAX_FILE_BYTES {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    // One byte past the bound tells a file of exactly the bound from a longer one.
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|error| ClientError::io(path, error))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large());
    }
    String::from_utf8(bytes).map_err(|error| {
        ClientError::io(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidData, error.utf8_error()),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A device that never ends is refused with its bound, named with the file.
    #[test]
    fn an_endless_device_is_refused_with_the_bound() {
        let error = read_bounded(Path::new("/dev/zero"), "a world file").unwrap_err();
        assert_eq!(
            error.to_string(),
            "/dev/zero is larger than 64 MiB, the most a world file takes"
        );
    }

    /// A small file is read whole.
    #[test]
    fn a_small_file_is_read() {
        let path = std::env::temp_dir().join(format!("read-bounded-{}.json", std::process::id()));
        std::fs::write(&path, "{}").unwrap();
        let text = read_bounded(&path, "a world file");
        std::fs::remove_file(&path).unwrap();
        assert_eq!(text.unwrap(), "{}");
    }
}
