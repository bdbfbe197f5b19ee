//! A model's saved record derived from its types: any `serde::Serialize` value written
//! in the [`StateWriter`] byte format, and read back with every length checked.
//!
//! Models derive `Serialize` and `Deserialize` on the structs that make up their state
//! (parameters a plant was built with, integrator states, flags) and call [`save`] and
//! [`restore`]: the layout is the order of the fields in the struct, so there is no
//! second, hand-kept list of fields to drift from the first. The format is not
//! self-describing (as bincode): the reader knows the type it expects.
//!
//! | serde type | bytes |
//! | --- | --- |
//! | `bool` | one byte, 0 or 1 (anything else refused) |
//! | integers, `f32`, `f64` | little-endian, their width (`f64` by bit pattern) |
//! | `char` | its code point as a `u32` |
//! | string, bytes | `u64` length, then the bytes (UTF-8 checked) |
//! | `Option` | a `bool`, then the value if `true` |
//! | unit, unit struct | nothing |
//! | newtype struct | the value |
//! | sequence (`Vec`), map | `u64` length, then the elements (keys and values) |
//! | tuple, tuple struct, array `[T; N]`, struct | the elements in order |
//! | enum | the variant's index as a `u32`, then its content |
//!
//! A `Vec<f64>` is therefore the same bytes as [`StateWriter::f64s`]. The values are
//! not range-checked here: a corrupt state can carry a right checksum, so models check
//! what they restore ([`crate::Field`], their constructors' validation).

use std::fmt;

use serde::de::{self, DeserializeOwned, IntoDeserializer, Visitor};
use serde::ser::{self, Serialize};

use crate::state_io::{StateError, StateReader, StateWriter};

/// Appends `value` to `out` in the record format.
///
/// Derived `Serialize` implementations of plain data never fail; a hand-written one
/// that reports an error makes this panic, which the FFI layer turns into `fmi2Error`.
pub fn save<T: Serialize + ?Sized>(out: &mut StateWriter, value: &T) {
    if let Err(e) = value.serialize(&mut RecordSerializer { out }) {
        panic!("a state record could not be serialized: {e}");
    }
}

/// Reads a `T` written by [`save`] from `input`.
pub fn restore<T: DeserializeOwned>(input: &mut StateReader<'_>) -> Result<T, StateError> {
    T::deserialize(&mut RecordDeserializer { input })
}

impl ser::Error for StateError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        StateError(msg.to_string())
    }
}

impl de::Error for StateError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        StateError(msg.to_string())
    }
}

struct RecordSerializer<'w> {
    out: &'w mut StateWriter,
}

impl RecordSerializer<'_> {
    fn len(&mut self, len: Option<usize>) -> Result<(), StateError> {
        let n = len.ok_or_else(|| {
            StateError("a sequence of unknown length cannot be saved in a state".into())
        })?;
        self.out.u64(n as u64);
        Ok(())
    }
}

impl<'a, 'w> ser::Serializer for &'a mut RecordSerializer<'w> {
    type Ok = ();
    type Error = StateError;
    type SerializeSeq = Self;
    type SerializeTuple = Self;
    type SerializeTupleStruct = Self;
    type SerializeTupleVariant = Self;
    type SerializeMap = Self;
    type SerializeStruct = Self;
    type SerializeStructVariant = Self;

    fn serialize_bool(self, v: bool) -> Result<(), StateError> {
        self.out.bool(v);
        Ok(())
    }
    fn serialize_i8(self, v: i8) -> Result<(), StateError> {
        self.out.bytes(&v.to_le_bytes());
        Ok(())
    }
    fn serialize_i16(self, v: i16) -> Result<(), StateError> {
        self.out.bytes(&v.to_le_bytes());
        Ok(())
    }
    fn serialize_i32(self, v: i32) -> Result<(), StateError> {
        self.out.i32(v);
        Ok(())
    }
    fn serialize_i64(self, v: i64) -> Result<(), StateError> {
        self.out.bytes(&v.to_le_bytes());
        Ok(())
    }
    fn serialize_u8(self, v: u8) -> Result<(), StateError> {
        self.out.u8(v);
        Ok(())
    }
    fn serialize_u16(self, v: u16) -> Result<(), StateError> {
        self.out.bytes(&v.to_le_bytes());
        Ok(())
    }
    fn serialize_u32(self, v: u32) -> Result<(), StateError> {
        self.out.u32(v);
        Ok(())
    }
    fn serialize_u64(self, v: u64) -> Result<(), StateError> {
        self.out.u64(v);
        Ok(())
    }
    fn serialize_f32(self, v: f32) -> Result<(), StateError> {
        self.out.bytes(&v.to_bits().to_le_bytes());
        Ok(())
    }
    fn serialize_f64(self, v: f64) -> Result<(), StateError> {
        self.out.f64(v);
        Ok(())
    }
    fn serialize_char(self, v: char) -> Result<(), StateError> {
        self.out.u32(u32::from(v));
        Ok(())
    }
    fn serialize_str(self, v: &str) -> Result<(), StateError> {
        self.out.str(v);
        Ok(())
    }
    fn serialize_bytes(self, v: &[u8]) -> Result<(), StateError> {
        self.out.u64(v.len() as u64);
        self.out.bytes(v);
        Ok(())
    }
    fn serialize_none(self) -> Result<(), StateError> {
        self.out.bool(false);
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), StateError> {
        self.out.bool(true);
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), StateError> {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), StateError> {
        Ok(())
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        index: u32,
        _: &'static str,
    ) -> Result<(), StateError> {
        self.out.u32(index);
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<(), StateError> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        index: u32,
        _: &'static str,
        value: &T,
    ) -> Result<(), StateError> {
        self.out.u32(index);
        value.serialize(self)
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<Self, StateError> {
        self.len(len)?;
        Ok(self)
    }
    fn serialize_tuple(self, _: usize) -> Result<Self, StateError> {
        Ok(self)
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Self, StateError> {
        Ok(self)
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        index: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self, StateError> {
        self.out.u32(index);
        Ok(self)
    }
    fn serialize_map(self, len: Option<usize>) -> Result<Self, StateError> {
        self.len(len)?;
        Ok(self)
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, StateError> {
        Ok(self)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        index: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self, StateError> {
        self.out.u32(index);
        Ok(self)
    }
}

/// Every compound is its elements in order: one implementation for each serde kind.
macro_rules! elements {
    ($($trait:ident :: $method:ident),* $(,)?) => {$(
        impl<'a, 'w> ser::$trait for &'a mut RecordSerializer<'w> {
            type Ok = ();
            type Error = StateError;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), StateError> {
                value.serialize(&mut **self)
            }
            fn end(self) -> Result<(), StateError> {
                Ok(())
            }
        }
    )*};
}

elements!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field,
    SerializeTupleVariant::serialize_field,
);

impl<'a, 'w> ser::SerializeMap for &'a mut RecordSerializer<'w> {
    type Ok = ();
    type Error = StateError;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), StateError> {
        key.serialize(&mut **self)
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), StateError> {
        value.serialize(&mut **self)
    }
    fn end(self) -> Result<(), StateError> {
        Ok(())
    }
}

impl<'a, 'w> ser::SerializeStruct for &'a mut RecordSerializer<'w> {
    type Ok = ();
    type Error = StateError;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        _: &'static str,
        value: &T,
    ) -> Result<(), StateError> {
        value.serialize(&mut **self)
    }
    fn end(self) -> Result<(), StateError> {
        Ok(())
    }
}

impl<'a, 'w> ser::SerializeStructVariant for &'a mut RecordSerializer<'w> {
    type Ok = ();
    type Error = StateError;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        _: &'static str,
        value: &T,
    ) -> Result<(), StateError> {
        value.serialize(&mut **self)
    }
    fn end(self) -> Result<(), StateError> {
        Ok(())
    }
}

struct RecordDeserializer<'r, 'a> {
    input: &'r mut StateReader<'a>,
}

impl RecordDeserializer<'_, '_> {
    fn array<const N: usize>(&mut self) -> Result<[u8; N], StateError> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.input.bytes(N)?);
        Ok(a)
    }

    /// A length prefix, refused when larger than the bytes left (every element takes
    /// at least one byte in the records models save), so a corrupt length cannot make
    /// the reader allocate more than the state's size.
    fn len(&mut self) -> Result<usize, StateError> {
        let n = self.input.u64()?;
        match usize::try_from(n) {
            Ok(n) if n <= self.input.remaining() => Ok(n),
            _ => Err(StateError(format!(
                "length {n} exceeds the {} bytes left",
                self.input.remaining()
            ))),
        }
    }
}

/// A sequence of `left` elements of the record (a `Vec`, a tuple, a struct's fields).
struct Elements<'d, 'r, 'a> {
    de: &'d mut RecordDeserializer<'r, 'a>,
    left: usize,
}

impl<'de> de::SeqAccess<'de> for Elements<'_, '_, '_> {
    type Error = StateError;
    fn next_element_seed<T: de::DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, StateError> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        seed.deserialize(&mut *self.de).map(Some)
    }
    fn size_hint(&self) -> Option<usize> {
        Some(self.left)
    }
}

impl<'de> de::MapAccess<'de> for Elements<'_, '_, '_> {
    type Error = StateError;
    fn next_key_seed<K: de::DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, StateError> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        seed.deserialize(&mut *self.de).map(Some)
    }
    fn next_value_seed<V: de::DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, StateError> {
        seed.deserialize(&mut *self.de)
    }
    fn size_hint(&self) -> Option<usize> {
        Some(self.left)
    }
}

impl<'de> de::EnumAccess<'de> for &mut RecordDeserializer<'_, '_> {
    type Error = StateError;
    type Variant = Self;
    fn variant_seed<V: de::DeserializeSeed<'de>>(
        self,
        seed: V,
    ) -> Result<(V::Value, Self), StateError> {
        let index = self.input.u32()?;
        let v = seed.deserialize(IntoDeserializer::<StateError>::into_deserializer(index))?;
        Ok((v, self))
    }
}

impl<'de> de::VariantAccess<'de> for &mut RecordDeserializer<'_, '_> {
    type Error = StateError;
    fn unit_variant(self) -> Result<(), StateError> {
        Ok(())
    }
    fn newtype_variant_seed<T: de::DeserializeSeed<'de>>(
        self,
        seed: T,
    ) -> Result<T::Value, StateError> {
        seed.deserialize(self)
    }
    fn tuple_variant<V: Visitor<'de>>(
        self,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, StateError> {
        visitor.visit_seq(Elements {
            de: self,
            left: len,
        })
    }
    fn struct_variant<V: Visitor<'de>>(
        self,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, StateError> {
        visitor.visit_seq(Elements {
            de: self,
            left: fields.len(),
        })
    }
}

impl<'de> de::Deserializer<'de> for &mut RecordDeserializer<'_, '_> {
    type Error = StateError;

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, StateError> {
        Err(StateError(
            "the state record is not self-describing: its reader must name each type".into(),
        ))
    }
    fn deserialize_bool<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        visitor.visit_bool(self.input.bool()?)
    }
    fn deserialize_i8<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        visitor.visit_i8(i8::from_le_bytes(self.array()?))
    }
    fn deserialize_i16<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        visitor.visit_i16(i16::from_le_bytes(self.array()?))
    }
    fn deserialize_i32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        visitor.visit_i32(self.input.i32()?)
    }
    fn deserialize_i64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        visitor.visit_i64(i64::from_le_bytes(self.array()?))
    }
    fn deserialize_u8<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        visitor.visit_u8(self.input.u8()?)
    }
    fn deserialize_u16<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        visitor.visit_u16(u16::from_le_bytes(self.array()?))
    }
    fn deserialize_u32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        visitor.visit_u32(self.input.u32()?)
    }
    fn deserialize_u64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        visitor.visit_u64(self.input.u64()?)
    }
    fn deserialize_f32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        visitor.visit_f32(f32::from_bits(u32::from_le_bytes(self.array()?)))
    }
    fn deserialize_f64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        visitor.visit_f64(self.input.f64()?)
    }
    fn deserialize_char<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        let code = self.input.u32()?;
        let c = char::from_u32(code)
            .ok_or_else(|| StateError(format!("{code:#x} is not a character")))?;
        visitor.visit_char(c)
    }
    fn deserialize_str<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        visitor.visit_string(self.input.str()?)
    }
    fn deserialize_string<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        visitor.visit_string(self.input.str()?)
    }
    fn deserialize_bytes<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        let n = self.len()?;
        visitor.visit_byte_buf(self.input.bytes(n)?.to_vec())
    }
    fn deserialize_byte_buf<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        self.deserialize_bytes(visitor)
    }
    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        if self.input.bool()? {
            visitor.visit_some(self)
        } else {
            visitor.visit_none()
        }
    }
    fn deserialize_unit<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        visitor.visit_unit()
    }
    fn deserialize_unit_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        visitor: V,
    ) -> Result<V::Value, StateError> {
        visitor.visit_unit()
    }
    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        visitor: V,
    ) -> Result<V::Value, StateError> {
        visitor.visit_newtype_struct(self)
    }
    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        let left = self.len()?;
        visitor.visit_seq(Elements { de: self, left })
    }
    fn deserialize_tuple<V: Visitor<'de>>(
        self,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, StateError> {
        visitor.visit_seq(Elements {
            de: self,
            left: len,
        })
    }
    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, StateError> {
        visitor.visit_seq(Elements {
            de: self,
            left: len,
        })
    }
    fn deserialize_map<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        let left = self.len()?;
        visitor.visit_map(Elements { de: self, left })
    }
    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, StateError> {
        visitor.visit_seq(Elements {
            de: self,
            left: fields.len(),
        })
    }
    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _: &'static str,
        _: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, StateError> {
        visitor.visit_enum(self)
    }
    fn deserialize_identifier<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, StateError> {
        visitor.visit_u32(self.input.u32()?)
    }
    fn deserialize_ignored_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, StateError> {
        Err(StateError(
            "the state record is not self-describing: nothing can be skipped".into(),
        ))
    }
    fn is_human_readable(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::{Deserialize, Serialize};

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    enum Source {
        Internal,
        Input,
    }

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    enum Plant {
        PointMass { inertia: f64, terms: Vec<[f64; 3]> },
        Muscles(Vec<f64>),
        Empty,
    }

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct Record {
        warned: bool,
        gains: [[f64; 2]; 2],
        source: Source,
        assist: Option<(f64, u32)>,
        plant: Option<Plant>,
        seed: i32,
        rng: u64,
        name: String,
    }

    fn sample() -> Record {
        Record {
            warned: true,
            gains: [[-1.5, -0.25], [f64::MIN_POSITIVE, -0.0]],
            source: Source::Input,
            assist: Some((0.5, 7)),
            plant: Some(Plant::PointMass {
                inertia: 0.07,
                terms: vec![[1.0, 2.0, 3.0]],
            }),
            seed: -3,
            rng: u64::MAX,
            name: "é".into(),
        }
    }

    #[test]
    fn records_round_trip_bit_for_bit() {
        let mut w = StateWriter::new();
        save(&mut w, &sample());
        let mut other = sample();
        other.plant = Some(Plant::Muscles(vec![f64::NAN]));
        save(&mut w, &other);
        save(&mut w, &Plant::Empty);
        let bytes = w.into_bytes();
        let mut r = StateReader::new(&bytes);
        let first: Record = restore(&mut r).unwrap();
        assert_eq!(first, sample());
        // -0.0 == 0.0, so the equality does not see the sign: the bits do.
        assert_eq!(first.gains[1][1].to_bits(), (-0.0f64).to_bits());
        let back: Record = restore(&mut r).unwrap();
        match back.plant {
            Some(Plant::Muscles(v)) => assert!(v[0].is_nan()),
            p => panic!("{p:?}"),
        }
        assert_eq!(restore::<Plant>(&mut r).unwrap(), Plant::Empty);
        r.finish().unwrap();
    }

    #[test]
    fn the_layout_is_the_field_order_in_the_state_writer_format() {
        #[derive(Serialize)]
        struct Small {
            flag: bool,
            x: f64,
            xs: Vec<f64>,
            pair: [f64; 2],
            tag: Source,
        }
        let mut derived = StateWriter::new();
        save(
            &mut derived,
            &Small {
                flag: true,
                x: 2.5,
                xs: vec![1.0, 2.0],
                pair: [3.0, 4.0],
                tag: Source::Input,
            },
        );
        let mut by_hand = StateWriter::new();
        by_hand.bool(true);
        by_hand.f64(2.5);
        by_hand.f64s(&[1.0, 2.0]);
        by_hand.f64(3.0);
        by_hand.f64(4.0);
        by_hand.u32(1);
        assert_eq!(derived.into_bytes(), by_hand.into_bytes());
    }

    #[test]
    fn corrupt_records_are_refused_with_the_reason() {
        let mut w = StateWriter::new();
        save(&mut w, &sample());
        let good = w.into_bytes();
        // every truncation
        for n in 0..good.len() {
            let mut r = StateReader::new(&good[..n]);
            assert!(restore::<Record>(&mut r).is_err(), "truncated at {n}");
        }
        // a bad boolean, a bad variant, a huge length
        let mut bad = good.clone();
        bad[0] = 2;
        let e = restore::<Record>(&mut StateReader::new(&bad)).unwrap_err();
        assert!(e.0.contains("invalid boolean byte 2"), "{e}");
        let variant = 1 + 32;
        let mut bad = good.clone();
        bad[variant..variant + 4].copy_from_slice(&9u32.to_le_bytes());
        let e = restore::<Record>(&mut StateReader::new(&bad)).unwrap_err();
        assert!(e.0.contains("integer `9`, expected variant index"), "{e}");
        let mut w = StateWriter::new();
        w.u64(u64::MAX);
        let bytes = w.into_bytes();
        let e = restore::<Vec<f64>>(&mut StateReader::new(&bytes)).unwrap_err();
        assert!(e.0.contains("exceeds the 0 bytes left"), "{e}");
    }
}
