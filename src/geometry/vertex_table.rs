//! Exact vertex merging for the loaders: an open-addressing table of vertex indices keyed
//! by the coordinates' bit patterns.
//!
//! The table stores only `u32` indices into the vertex list (4 bytes a slot, at most half
//! full) and compares against the vertices themselves, so a 5M-triangle STL's 2.5M
//! distinct vertices take a 32 MB table rather than a map holding every key again.

use crate::math::Point;

/// A slot no vertex uses.
const EMPTY: u32 = u32::MAX;

/// Vertex indices by exact position (`-0` must already be folded into `0`).
pub(crate) struct VertexTable {
    slots: Vec<u32>,
}

impl VertexTable {
    /// A table with room for about `vertices` distinct vertices before it grows.
    pub(crate) fn with_capacity(vertices: usize) -> Self {
        VertexTable {
            slots: vec![EMPTY; slots_for(vertices)],
        }
    }

    /// The index of the vertex at exactly `p` in `vertices`, appending it first if new.
    #[inline]
    pub(crate) fn index_of(
        &mut self,
        p: [f64; 3],
        vertices: &mut Vec<Point>,
    ) -> Result<u32, String> {
        if 2 * (vertices.len() + 1) > self.slots.len() {
            self.grow(vertices);
        }
        let slot = match self.probe(p.map(f64::to_bits), vertices) {
            Ok(s) => return Ok(s),
            Err(slot) => slot,
        };
        let index = u32::try_from(vertices.len())
            .ok()
            .filter(|&k| k != EMPTY)
            .ok_or_else(|| "more than 4294967294 distinct vertices".to_string())?;
        self.slots[slot] = index;
        vertices.push(Point::new(p[0], p[1], p[2]));
        Ok(index)
    }

    /// Where the vertex with coordinate bits `key` is: `Ok` its index, or `Err` the empty
    /// slot where it would go (`usize::MAX` if the table names a vertex `vertices` lacks,
    /// which a table of those vertices never does).
    #[inline]
    fn probe(&self, key: [u64; 3], vertices: &[Point]) -> Result<u32, usize> {
        let mask = self.slots.len() - 1;
        let mut i = hash(key) as usize & mask;
        loop {
            let s = self.slots[i];
            if s == EMPTY {
                return Err(i);
            }
            let Some(v) = vertices.get(s as usize) else {
                return Err(usize::MAX);
            };
            if [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()] == key {
                return Ok(s);
            }
            i = (i + 1) & mask;
        }
    }

    /// The index of the vertex at exactly `p` in `vertices`, if there is one. Only reads
    /// the table, so several threads may look up at once.
    #[inline]
    pub(crate) fn find(&self, p: [f64; 3], vertices: &[Point]) -> Option<u32> {
        self.probe(p.map(f64::to_bits), vertices).ok()
    }

    /// A table of `vertices` (distinct positions), with room to grow.
    pub(crate) fn of(vertices: &[Point]) -> Self {
        let mut t = VertexTable { slots: Vec::new() };
        t.grow(vertices);
        t
    }

    /// Doubles the table (at least) and re-inserts every vertex.
    fn grow(&mut self, vertices: &[Point]) {
        let mut slots = vec![EMPTY; slots_for(2 * vertices.len() + 16)];
        let mask = slots.len() - 1;
        for (k, v) in vertices.iter().enumerate() {
            let mut i = hash([v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]) as usize & mask;
            while slots[i] != EMPTY {
                i = (i + 1) & mask;
            }
            slots[i] = k as u32;
        }
        self.slots = slots;
    }
}

/// A power of two at least twice `vertices` (and at least 16).
fn slots_for(vertices: usize) -> usize {
    vertices.saturating_mul(2).max(16).next_power_of_two()
}

/// A multiply-rotate hash (FxHash style) with a final avalanche, so that float bit
/// patterns whose low bits are all zero (f32 widened to f64) still spread over the table.
#[inline]
fn hash(key: [u64; 3]) -> u64 {
    let mut h = 0u64;
    for x in key {
        h = (h.rotate_left(5) ^ x).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    h ^= h >> 33;
    h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
    h ^ (h >> 33)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_positions_share_an_index_and_growth_keeps_them() {
        let mut t = VertexTable::with_capacity(1);
        let mut v = Vec::new();
        let mut expect = Vec::new();
        // 3000 distinct points (forcing several growths), each asked for twice.
        for k in 0..3000 {
            let p = [k as f64 * 0.25, (k % 7) as f64, -(k as f64)];
            expect.push(t.index_of(p, &mut v).unwrap());
        }
        for k in (0..3000).rev() {
            let p = [k as f64 * 0.25, (k % 7) as f64, -(k as f64)];
            assert_eq!(t.index_of(p, &mut v).unwrap(), expect[k]);
        }
        assert_eq!(v.len(), 3000);
        assert_eq!(expect, (0..3000).collect::<Vec<u32>>());
        // Bitwise: the next float up is another vertex.
        let q = [f64::from_bits(0.25f64.to_bits() + 1), 0.0, 0.0];
        assert_eq!(t.index_of(q, &mut v).unwrap(), 3000);
        // `find` reads what `index_of` stored, and so does a table rebuilt from the list.
        for table in [&t, &VertexTable::of(&v)] {
            assert_eq!(table.find(q, &v), Some(3000));
            assert_eq!(table.find([0.25, 1.0, -1.0], &v), Some(1));
            assert_eq!(table.find([0.25, 1.0, -2.0], &v), None);
        }
    }
}
