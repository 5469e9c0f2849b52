//! `load_yaml`: YAML files as xacro values (dicts with dotted access, lists, scalars), through
//! the `saphyr` crate (YAML 1.2). xacro's unit tags are honoured: `!radians`, `!degrees`,
//! `!meters`, `!millimeters`, `!foot`, `!inches` turn the tagged scalar (a number or an
//! expression such as `pi/2`) into a float in radians or metres.

use super::expr::DictBuilder;
use super::expr::{Eval, EvalError, Host, Names};
use super::scope::Scope;
use super::value::Value;
use saphyr::Scalar;
use saphyr_parser::{Event, Parser, ScalarStyle, Tag};
use std::borrow::Cow;
use std::collections::HashMap;
use std::rc::Rc;

/// Deepest nesting of YAML collections accepted.
const MAX_DEPTH: usize = 64;

/// The unit tags and their factors to radians or metres.
const UNITS: [(&str, f64); 6] = [
    ("radians", 1.0),
    ("degrees", std::f64::consts::PI / 180.0),
    ("meters", 1.0),
    ("millimeters", 0.001),
    ("foot", 0.3048),
    ("inches", 0.0254),
];

/// An open collection while the events are read.
enum Open {
    Seq(Vec<Value>, usize),
    Map(DictBuilder, Option<Value>, usize),
}

/// Parses YAML text holding one document (an empty file is `None`), from the parser's events
/// with a stack of its own (no recursion, no tree of the parser's to drop: collections nested
/// 200,000 deep overflowed a 64 MiB stack in `saphyr`'s loader), at most [`MAX_DEPTH`] open
/// collections. A file of several documents is refused (xacro's `yaml.safe_load` refuses
/// them too), and so is an integer that does not fit 64 bits (it used to become a float
/// silently). Later keys replace earlier equal ones, as in PyYAML; unhashable keys (lists,
/// dicts) are refused, as in PyYAML.
pub(crate) fn load(text: &str) -> Result<Value, String> {
    let mut stack: Vec<Open> = Vec::new();
    let mut anchors: HashMap<usize, Value> = HashMap::new();
    let mut docs = 0usize;
    let mut result: Option<Value> = None;
    let msg = |e: EvalError| match e {
        EvalError::Other(m) | EvalError::Undefined(m) => m,
        EvalError::Nested(x) => x.kind.to_string(),
    };
    for ev in Parser::new_from_str(text) {
        let (ev, _) = ev.map_err(|e| e.to_string())?;
        let (value, anchor) = match ev {
            Event::StreamStart | Event::StreamEnd | Event::Nothing | Event::DocumentEnd => continue,
            Event::DocumentStart(_) => {
                docs += 1;
                if docs > 1 {
                    return Err(
                        "the file holds more than one YAML document (separated by ---); load_yaml reads a file of one"
                            .into(),
                    );
                }
                continue;
            }
            Event::Alias(id) => (
                anchors
                    .get(&id)
                    .cloned()
                    .ok_or("an alias to an anchor not defined before it")?,
                0,
            ),
            Event::Scalar(v, style, aid, tag) => (scalar_value(v, style, tag.as_deref())?, aid),
            ev @ (Event::SequenceStart(..) | Event::MappingStart(..)) => {
                let (Event::SequenceStart(aid, tag) | Event::MappingStart(aid, tag)) = &ev else {
                    unreachable!("matched above")
                };
                let aid = *aid;
                if let Some(name) = unit_of(tag.as_deref()) {
                    return Err(format!("!{name} needs a number"));
                }
                if stack.len() >= MAX_DEPTH {
                    return Err(format!("collections nested deeper than {MAX_DEPTH}"));
                }
                stack.push(if matches!(ev, Event::SequenceStart(..)) {
                    Open::Seq(Vec::new(), aid)
                } else {
                    Open::Map(DictBuilder::default(), None, aid)
                });
                continue;
            }
            Event::SequenceEnd | Event::MappingEnd => match stack.pop() {
                Some(Open::Seq(items, aid)) => (Value::List(Rc::new(items)), aid),
                Some(Open::Map(d, _, aid)) => (Value::Dict(Rc::new(d.finish())), aid),
                None => return Err("a collection end without its start".into()),
            },
        };
        if anchor > 0 {
            anchors.insert(anchor, value.clone());
        }
        match stack.last_mut() {
            None => result = Some(value),
            Some(Open::Seq(items, _)) => items.push(value),
            Some(Open::Map(d, key, _)) => match key.take() {
                None => *key = Some(value),
                Some(k) => d.insert(k, value).map_err(msg)?,
            },
        }
    }
    Ok(result.unwrap_or(Value::None))
}

/// The unit a tag names (`!degrees`, ..), if it is one of xacro's.
fn unit_of(tag: Option<&Tag>) -> Option<&'static str> {
    let tag = tag?;
    (tag.handle == "!")
        .then(|| UNITS.iter().find(|(n, _)| *n == tag.suffix))
        .flatten()
        .map(|(n, _)| *n)
}

/// A scalar as a value: YAML 1.2 core schema (quoted scalars are strings), xacro's unit tags
/// turning a number or an expression into a float, an integer past 64 bits refused.
fn scalar_value(v: Cow<'_, str>, style: ScalarStyle, tag: Option<&Tag>) -> Result<Value, String> {
    if let Some(name) = unit_of(tag) {
        let factor = UNITS.iter().find(|(n, _)| *n == name).map_or(1.0, |u| u.1);
        let x = match scalar_value(v, style, None)? {
            Value::Str(s) => eval_number(&s).map_err(|e| {
                format!(
                    "!{name} {}: invalid expression ({})",
                    one_line(&s),
                    one_line(&e)
                )
            })?,
            v => v
                .as_f64()
                .ok_or_else(|| format!("!{name} needs a number"))?,
        };
        return Ok(Value::Float(x * factor));
    }
    if style == ScalarStyle::Plain
        && tag.is_none()
        && looks_integer(&v)
        && !matches!(Scalar::parse_from_cow(v.clone()), Scalar::Integer(_))
    {
        return Err(format!(
            "the integer {} does not fit in 64 bits (expressions use 64-bit integers)",
            one_line(&v)
        ));
    }
    let tag = tag.map(|t| Cow::Owned(t.clone()));
    Scalar::parse_from_cow_and_metadata(v, style, tag.as_ref())
        .map(|s| scalar(&s))
        .ok_or_else(|| "a value that does not match its YAML tag".into())
}

/// A scalar quoted in a message: at most 40 characters, line breaks and other control
/// characters escaped, so that the message stays one line (found by the `yaml` fuzz target: a
/// multi-line scalar under `!meters` came back in a message of several lines).
fn one_line(s: &str) -> String {
    let mut out: String = s.chars().take(40).flat_map(char::escape_debug).collect();
    if s.chars().nth(40).is_some() {
        out.push_str("...");
    }
    out
}

/// Whether a plain scalar reads as a YAML 1.2 core-schema integer (decimal with an optional
/// sign, `0x..`, `0o..`), whatever its size.
fn looks_integer(s: &str) -> bool {
    let digits = |t: &str, radix: u32| !t.is_empty() && t.chars().all(|c| c.is_digit(radix));
    if let Some(h) = s.strip_prefix("0x") {
        return digits(h, 16);
    }
    if let Some(o) = s.strip_prefix("0o") {
        return digits(o, 8);
    }
    digits(s.strip_prefix(['-', '+']).unwrap_or(s), 10)
}

fn scalar(s: &Scalar) -> Value {
    match s {
        Scalar::Null => Value::None,
        Scalar::Boolean(b) => Value::Bool(*b),
        Scalar::Integer(i) => Value::Int(*i),
        Scalar::FloatingPoint(f) => Value::Float(f.0),
        Scalar::String(s) => Value::str(s),
    }
}

/// A host with nothing but xacro's globals, for unit-tag expressions: work done, nesting.
struct Globals(usize, usize);

impl Host for Globals {
    fn get(&mut self, _: &Rc<Scope>, _: &str) -> Result<Option<Value>, EvalError> {
        Ok(None)
    }
    fn load_yaml(&mut self, _: &str) -> Result<Value, EvalError> {
        Err(EvalError::Other("load_yaml inside a YAML unit tag".into()))
    }
    fn arg(&mut self, name: &str) -> Result<String, EvalError> {
        Err(EvalError::Undefined(name.to_string()))
    }
    fn arg_opt(&mut self, _: &str) -> Option<String> {
        None
    }
    fn abs_filename(&mut self, f: &str) -> String {
        f.to_string()
    }
    fn find(&mut self, name: &str) -> Result<String, EvalError> {
        Err(EvalError::Undefined(name.to_string()))
    }
    fn dirname(&mut self) -> String {
        ".".into()
    }
    fn message(&mut self, _: &str, _: String) {}
    fn tick(&mut self, n: usize) -> Result<(), EvalError> {
        self.0 += n;
        if self.0 > 100_000 {
            return Err(EvalError::Other("expression too costly".into()));
        }
        Ok(())
    }
    fn enter(&mut self) -> Result<(), EvalError> {
        self.1 += 1;
        if self.1 > super::limits::MAX_NESTING {
            self.1 -= 1;
            return Err(EvalError::Other(format!(
                "expression nested deeper than {}",
                super::limits::MAX_NESTING
            )));
        }
        Ok(())
    }
    fn leave(&mut self) {
        self.1 -= 1;
    }
}

fn eval_number(s: &str) -> Result<f64, String> {
    let mut host = Globals(0, 0);
    let mut ev = Eval::new(Names::Xacro(Rc::new(Scope::default())), &mut host);
    match ev.eval_str(s) {
        Ok(v) => v
            .as_f64()
            .ok_or_else(|| format!("'{}' is not a number", v.to_py_str())),
        Err(EvalError::Undefined(n)) => Err(format!("name '{n}' is not defined")),
        Err(EvalError::Other(m)) => Err(m),
        Err(EvalError::Nested(x)) => Err(x.kind.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaml_values_and_unit_tags() {
        let v = load(
            "a: 1\nb: [1.5, x, true]\nc: !degrees 180\nd: !millimeters 5\ne: !radians pi/2\nf: ~\n",
        )
        .unwrap();
        let Value::Dict(d) = v else { panic!("a dict") };
        let get = |k: &str| {
            d.iter()
                .find(|(x, _)| x.to_py_str() == k)
                .unwrap()
                .1
                .clone()
        };
        assert!(matches!(get("a"), Value::Int(1)));
        assert_eq!(get("b").to_py_str(), "[1.5, 'x', True]");
        assert!(matches!(get("c"), Value::Float(x) if x == std::f64::consts::PI));
        assert!(matches!(get("d"), Value::Float(x) if x == 0.005));
        assert!(matches!(get("e"), Value::Float(x) if x == std::f64::consts::FRAC_PI_2));
        assert!(matches!(get("f"), Value::None));
        assert!(load("a: [1, 2").is_err());
        // Found by the yaml fuzz target: a multi-line scalar under a unit tag is quoted on
        // one line.
        // (An empty line inside a plain scalar folds to a line break.)
        let e = load("a: !meters 0.5\n\n  x\n").unwrap_err();
        assert!(!e.contains('\n'), "{e}");
        assert!(e.contains("!meters 0.5\\nx: invalid expression"), "{e}");
    }
}
