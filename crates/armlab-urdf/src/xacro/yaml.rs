//! `load_yaml`: YAML files as xacro values (dicts with dotted access, lists, scalars), through
//! the `saphyr` crate (YAML 1.2). xacro's unit tags are honoured: `!radians`, `!degrees`,
//! `!meters`, `!millimeters`, `!foot`, `!inches` turn the tagged scalar (a number or an
//! expression such as `pi/2`) into a float in radians or metres.

use super::expr::{Eval, EvalError, Host, Names};
use super::scope::Scope;
use super::value::Value;
use saphyr::{Scalar, ScalarStyle, Yaml, YamlLoader};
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

/// Parses YAML text holding one document (an empty file is `None`). A file of several
/// documents is refused (xacro's `yaml.safe_load` refuses them too), and so is an integer that
/// does not fit 64 bits (it used to become a float silently).
pub(crate) fn load(text: &str) -> Result<Value, String> {
    let mut parser = saphyr_parser::Parser::new_from_str(text);
    let mut loader: YamlLoader<Yaml> = YamlLoader::default();
    // Scalars stay text (`Yaml::Representation`) so that `convert` sees integers as written.
    loader.early_parse(false);
    parser.load(&mut loader, true).map_err(|e| e.to_string())?;
    if let Some(e) = loader.error() {
        return Err(e.to_string());
    }
    let docs = loader.into_documents();
    match docs.as_slice() {
        [] => Ok(Value::None),
        [d] => convert(d, 0),
        more => Err(format!(
            "the file holds {} YAML documents (separated by ---); load_yaml reads a file of one",
            more.len()
        )),
    }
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

fn convert(y: &Yaml, depth: usize) -> Result<Value, String> {
    if depth > MAX_DEPTH {
        return Err(format!("collections nested deeper than {MAX_DEPTH}"));
    }
    Ok(match y {
        Yaml::Value(s) => scalar(s),
        Yaml::Representation(s, style, tag) => {
            if *style == ScalarStyle::Plain
                && tag.is_none()
                && looks_integer(s)
                && !matches!(Scalar::parse_from_cow(s.clone()), Scalar::Integer(_))
            {
                let cut: String = s.chars().take(40).collect();
                let more = if cut.len() < s.len() { "..." } else { "" };
                return Err(format!(
                    "the integer {cut}{more} does not fit in 64 bits (expressions use 64-bit integers)"
                ));
            }
            match Yaml::value_from_cow_and_metadata(s.clone(), *style, tag.as_ref()) {
                Yaml::Representation(s, _, _) => Value::str(&s),
                parsed => convert(&parsed, depth)?,
            }
        }
        Yaml::Sequence(v) => Value::List(Rc::new(
            v.iter()
                .map(|x| convert(x, depth + 1))
                .collect::<Result<_, _>>()?,
        )),
        Yaml::Mapping(m) => {
            let mut out = Vec::with_capacity(m.len());
            for (k, v) in m.iter() {
                out.push((convert(k, depth + 1)?, convert(v, depth + 1)?));
            }
            Value::Dict(Rc::new(out))
        }
        Yaml::Tagged(tag, node) => {
            let unit = (tag.handle == "!")
                .then(|| UNITS.iter().find(|(n, _)| *n == tag.suffix))
                .flatten();
            match unit {
                None => convert(node, depth + 1)?,
                Some((name, factor)) => {
                    let x = match convert(node, depth + 1)? {
                        Value::Str(s) => eval_number(&s)
                            .map_err(|e| format!("!{name} {s}: invalid expression ({e})"))?,
                        v => v
                            .as_f64()
                            .ok_or_else(|| format!("!{name} needs a number"))?,
                    };
                    Value::Float(x * factor)
                }
            }
        }
        Yaml::Alias(_) => return Err("unresolved YAML alias".into()),
        Yaml::BadValue => return Err("a value that does not match its YAML tag".into()),
    })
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
    }
}
