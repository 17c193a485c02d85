//! What a built library asks of the system that loads it: the newest glibc symbol
//! version among the versions its undefined symbols need (the `.gnu.version_r` section).

use object::Endianness;
use object::read::elf::ElfFile64;

/// The newest `GLIBC_x.y` the library needs, as (x, y); None if it names none.
pub fn newest_glibc(data: &[u8]) -> Result<Option<(u32, u32)>, String> {
    let err = |e: object::Error| format!("reading the library's ELF: {e}");
    let elf = ElfFile64::<Endianness>::parse(data).map_err(err)?;
    let endian = elf.endian();
    let sections = elf.elf_section_table();
    let mut newest = None;
    if let Some((mut needs, link)) = sections.gnu_verneed(endian, data).map_err(err)? {
        let strings = sections.strings(endian, data, link).map_err(err)?;
        while let Some((_, mut versions)) = needs.next().map_err(err)? {
            while let Some(v) = versions.next().map_err(err)? {
                if let Some(x) = glibc_version(v.name(endian, strings).map_err(err)?) {
                    newest = newest.max(Some(x));
                }
            }
        }
    }
    Ok(newest)
}

/// `GLIBC_2.17` → (2, 17); `GLIBC_2.2.5` → (2, 2); anything else → None.
fn glibc_version(name: &[u8]) -> Option<(u32, u32)> {
    let rest = std::str::from_utf8(name).ok()?.strip_prefix("GLIBC_")?;
    let mut parts = rest.split('.');
    Some((parts.next()?.parse().ok()?, parts.next()?.parse().ok()?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn versions_are_read_as_numbers() {
        assert_eq!(glibc_version(b"GLIBC_2.17"), Some((2, 17)));
        assert_eq!(glibc_version(b"GLIBC_2.2.5"), Some((2, 2)));
        assert_eq!(glibc_version(b"GLIBC_PRIVATE"), None);
        assert_eq!(glibc_version(b"GCC_3.0"), None);
        // numerically, not as text: 2.17 is newer than 2.3
        assert!(glibc_version(b"GLIBC_2.17") > glibc_version(b"GLIBC_2.3"));
    }

    /// The host build of this crate's library (tests run after it is built) needs a
    /// glibc at least as new as the 2.2.5 of x86-64's first symbol versions.
    #[test]
    fn reads_a_real_library() {
        let exe = std::fs::read(std::env::current_exe().unwrap()).unwrap();
        let v = newest_glibc(&exe).unwrap();
        assert!(v >= Some((2, 2)), "{v:?}");
    }
}
