//! Property and macro tables: a chain of scopes, as xacro's `Table`.
//!
//! A property is stored unevaluated (its text) and evaluated at its first use in the scope that
//! defines it (lazy evaluation, xacro's default); a property being evaluated is marked so that a
//! property whose value needs itself is refused as a circular definition.

use super::dom::Elem;
use super::model::Value;
pub(crate) use super::model::{Scope, Slot};
use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;

impl Scope {
    pub(crate) fn child(parent: &Rc<Scope>, is_ns: bool) -> Rc<Scope> {
        Rc::new(Scope {
            vars: RefCell::default(),
            parent: Some(parent.clone()),
            is_ns,
        })
    }

    /// Sets an evaluated value.
    pub(crate) fn set(&self, name: &str, v: Value) {
        self.vars
            .borrow_mut()
            .insert(name.to_string(), Slot::Val(v));
    }

    /// The table (this or an ancestor) that defines `name`.
    pub(crate) fn owner(self: &Rc<Self>, name: &str) -> Option<Rc<Scope>> {
        let mut s = Some(self.clone());
        while let Some(t) = s {
            if t.vars.borrow().contains_key(name) {
                return Some(t);
            }
            s = t.parent.clone();
        }
        None
    }

    /// The outermost table (xacro's global property scope).
    pub(crate) fn top(self: &Rc<Self>) -> Rc<Scope> {
        let mut t = self.clone();
        while let Some(p) = t.parent.clone() {
            t = p;
        }
        t
    }

    /// Removes `name` from this table and every ancestor (`remove="true"`).
    pub(crate) fn remove(self: &Rc<Self>, name: &str) {
        let mut s = Some(self.clone());
        while let Some(t) = s {
            t.vars.borrow_mut().remove(name);
            s = t.parent.clone();
        }
    }
}

/// A macro definition.
#[derive(Debug)]
pub(crate) struct MacroDef {
    /// The `xacro:macro` element (its children are the body).
    pub body: Rc<Elem>,
    /// Parameter names in order (`*name` and `**name` for blocks).
    pub params: Vec<String>,
    /// Defaults: `(forward from the caller, default text)` per parameter that has one.
    pub defaults: HashMap<String, (bool, Option<String>)>,
}

/// An entry of a macro table.
#[derive(Debug, Clone)]
pub(crate) enum MacroSlot {
    Def(Rc<MacroDef>),
    Ns(Rc<Macros>),
}

/// One table of macros.
#[derive(Debug, Default)]
pub(crate) struct Macros {
    pub map: RefCell<HashMap<String, MacroSlot>>,
    pub parent: Option<Rc<Macros>>,
}

impl Macros {
    pub(crate) fn child(parent: &Rc<Macros>) -> Rc<Macros> {
        Rc::new(Macros {
            map: RefCell::default(),
            parent: Some(parent.clone()),
        })
    }

    /// Looks `name` up here and in the ancestors.
    pub(crate) fn get(self: &Rc<Self>, name: &str) -> Option<MacroSlot> {
        let mut s = Some(self.clone());
        while let Some(t) = s {
            if let Some(m) = t.map.borrow().get(name) {
                return Some(m.clone());
            }
            s = t.parent.clone();
        }
        None
    }
}
