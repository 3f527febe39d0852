//! Every MCAP record's layout checked before it is parsed: each length prefix inside a record
//! (a string, a byte array, a map) must fit in what the record has left. mcap's parser reserves
//! what a prefix says before it reads, so a damaged prefix would ask for gigabytes (found by the
//! `recording` fuzz target: a chunk header's compression string declaring 2.9 GB).
//!
//! Layouts from the MCAP specification (<https://mcap.dev/spec>), record by opcode.

/// A field of a record.
#[derive(Clone, Copy)]
enum Field {
    /// Bytes of a fixed size.
    Fixed(usize),
    /// A string or byte array with a u32 length prefix.
    Str,
    /// A byte array with a u64 length prefix.
    Bytes64,
    /// A map with a u32 byte-length prefix whose entries are fixed-size (u16 → u64 …).
    FixedMap,
    /// A map with a u32 byte-length prefix whose entries are string → string.
    StringMap,
    /// The rest of the record.
    Rest,
}

use Field::*;

fn layout(opcode: u8) -> Option<&'static [Field]> {
    Some(match opcode {
        0x01 => &[Str, Str],                                      // header
        0x02 => &[Fixed(20)],                                     // footer
        0x03 => &[Fixed(2), Str, Str, Str],                       // schema
        0x04 => &[Fixed(4), Str, Str, StringMap],                 // channel
        0x05 => &[Fixed(22), Rest],                               // message
        0x06 => &[Fixed(28), Str, Bytes64],                       // chunk
        0x07 => &[Fixed(2), FixedMap],                            // message index
        0x08 => &[Fixed(32), FixedMap, Fixed(8), Str, Fixed(16)], // chunk index
        0x09 => &[Fixed(16), Str, Str, Bytes64, Fixed(4)],        // attachment
        0x0A => &[Fixed(40), Str, Str],                           // attachment index
        0x0B => &[Fixed(42), FixedMap],                           // statistics
        0x0C => &[Str, StringMap],                                // metadata
        0x0D => &[Fixed(16), Str],                                // metadata index
        0x0E => &[Fixed(17)],                                     // summary offset
        0x0F => &[Fixed(4)],                                      // data end
        _ => return None,
    })
}

fn take<'a>(body: &mut &'a [u8], n: usize, what: &str) -> Result<&'a [u8], String> {
    if body.len() < n {
        return Err(format!("{what} needs {n} bytes, {} are left", body.len()));
    }
    let (head, rest) = body.split_at(n);
    *body = rest;
    Ok(head)
}

fn prefixed<'a>(body: &mut &'a [u8], width: usize, what: &str) -> Result<&'a [u8], String> {
    let len = take(body, width, what)?;
    let n = if width == 4 {
        u32::from_le_bytes(len.try_into().expect("4 bytes")) as u64
    } else {
        u64::from_le_bytes(len.try_into().expect("8 bytes"))
    };
    if n > body.len() as u64 {
        return Err(format!(
            "{what} declares {n} bytes, the record has {} left",
            body.len()
        ));
    }
    take(body, n as usize, what)
}

/// `Ok` when every length inside a record of `opcode` fits in its `body`; unknown opcodes are
/// not checked (they are not parsed either).
pub fn check(opcode: u8, body: &[u8]) -> Result<(), String> {
    let Some(fields) = layout(opcode) else {
        return Ok(());
    };
    let mut rest = body;
    for field in fields {
        match field {
            Fixed(n) => {
                take(&mut rest, *n, "a field")?;
            }
            Str => {
                prefixed(&mut rest, 4, "a string")?;
            }
            Bytes64 => {
                prefixed(&mut rest, 8, "a byte array")?;
            }
            FixedMap => {
                prefixed(&mut rest, 4, "a map")?;
            }
            StringMap => {
                let mut map = prefixed(&mut rest, 4, "a map")?;
                while !map.is_empty() {
                    prefixed(&mut map, 4, "a map key")?;
                    prefixed(&mut map, 4, "a map value")?;
                }
            }
            Rest => rest = &[],
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_length_prefix_beyond_the_record_is_refused_and_a_good_one_passes() {
        // Metadata: name "ab", map {"k": "v"}.
        let mut good = Vec::new();
        good.extend(2u32.to_le_bytes());
        good.extend(b"ab");
        let mut map = Vec::new();
        map.extend(1u32.to_le_bytes());
        map.extend(b"k");
        map.extend(1u32.to_le_bytes());
        map.extend(b"v");
        good.extend((map.len() as u32).to_le_bytes());
        good.extend(&map);
        assert_eq!(check(0x0C, &good), Ok(()));
        // The name's prefix damaged to ~2.9 GB (the fuzzer's find, in a chunk header's string).
        let mut bad = good.clone();
        bad[..4].copy_from_slice(&2_928_048_611u32.to_le_bytes());
        let e = check(0x0C, &bad).unwrap_err();
        assert!(e.contains("declares 2928048611 bytes"), "{e}");
        // A map value's prefix beyond the map.
        let mut bad = good.clone();
        let at = good.len() - 5;
        bad[at..at + 4].copy_from_slice(&9u32.to_le_bytes());
        assert!(check(0x0C, &bad).is_err());
        // A record shorter than its fixed part.
        assert!(check(0x02, &[0; 19]).is_err());
        assert_eq!(check(0x02, &[0; 20]), Ok(()));
    }
}
