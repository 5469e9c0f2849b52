//! One test per language feature: a small xacro text and the XML it must expand to, written by
//! hand from xacro's documented behaviour (and checked against PyPI `xacro` where noted).
//! Documents are compared in a canonical form (attributes sorted, whitespace-only text dropped).

use super::*;
use std::fmt::Write as _;

const NS: &str = r#"xmlns:xacro="http://www.ros.org/wiki/xacro""#;

fn canon_node(n: roxmltree::Node, out: &mut String) {
    let tag = n.tag_name();
    let name = match tag.namespace().and_then(|u| n.lookup_prefix(u)) {
        Some(p) => format!("{p}:{}", tag.name()),
        None => tag.name().to_string(),
    };
    let mut attrs: Vec<(String, String)> = n
        .attributes()
        .map(|a| (a.name().to_string(), a.value().to_string()))
        .collect();
    attrs.sort();
    let _ = write!(out, "<{name}");
    for (k, v) in attrs {
        let _ = write!(out, " {k}={v:?}");
    }
    out.push('>');
    for c in n.children() {
        if c.is_element() {
            canon_node(c, out);
        } else if let Some(t) = c.text() {
            if !t.trim().is_empty() {
                out.push_str(t.trim());
            }
        }
    }
    let _ = write!(out, "</{name}>");
}

fn canon(xml: &str) -> String {
    let doc = roxmltree::Document::parse(xml).unwrap_or_else(|e| panic!("{e}: {xml}"));
    let mut out = String::new();
    canon_node(doc.root_element(), &mut out);
    out
}

fn body(inner: &str) -> String {
    format!("<robot name=\"r\" {NS}>\n{inner}\n</robot>")
}

fn expand_with(inner: &str, opts: &XacroOptions, search: &SearchPath) -> Result<String, UrdfError> {
    expand_str(&body(inner), "t.xacro", search, opts).map(|e| e.urdf)
}

fn expand(inner: &str) -> String {
    expand_with(inner, &XacroOptions::default(), &SearchPath::new())
        .unwrap_or_else(|e| panic!("{e}"))
}

fn check(inner: &str, expected_inner: &str) {
    let got = canon(&expand(inner));
    let want = canon(&format!("<robot name=\"r\">{expected_inner}</robot>"));
    assert_eq!(got, want, "\nxacro: {inner}");
}

fn error(inner: &str) -> UrdfError {
    match expand_with(inner, &XacroOptions::default(), &SearchPath::new()) {
        Ok(x) => panic!("expected an error, got {x}"),
        Err(e) => e,
    }
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("armlab-xacro-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn properties_numbers_and_lazy_evaluation() {
    // Python: str(2*3) == '6', str(6/4) == '1.5', str(1/3) == '0.3333333333333333',
    // str(2**0.5) == '1.4142135623730951'; a literal '0.5' is a float, '3' an int.
    check(
        r#"<xacro:property name="a" value="3"/>
           <xacro:property name="b" value="${a * c}"/>
           <xacro:property name="c" value="0.5"/>
           <t v1="${2*3}" v2="${6/4}" v3="${1/3}" v4="${2**0.5}" v5="${b}" v6="${a // 2} ${a % 2} ${-7 // 2}"/>"#,
        r#"<t v1="6" v2="1.5" v3="0.3333333333333333" v4="1.4142135623730951" v5="1.5" v6="1 1 -4"/>"#,
    );
    // default only sets an undefined property; remove deletes it; a string stays a string.
    check(
        r#"<xacro:property name="x" value="1"/>
           <xacro:property name="x" default="2"/>
           <xacro:property name="y" default="2"/>
           <xacro:property name="s" value="left_arm"/>
           <t x="${x}" y="${y}" s="${s.upper()}" q="${'it' + 's'}"/>
           <xacro:property name="y" remove="true"/>
           <xacro:property name="y" default="3"/>
           <u y="${y}"/>"#,
        r#"<t x="1" y="2" s="LEFT_ARM" q="its"/><u y="3"/>"#,
    );
    // $$ escapes; a property evaluated eagerly with lazy_eval="false".
    check(
        r#"<xacro:property name="n" value="2"/>
           <xacro:property name="m" value="${n + 1}" lazy_eval="false"/>
           <xacro:property name="n" value="10"/>
           <t a="$${n}" b="${m}" c="$$(arg x)" d="cost $5"/>"#,
        r#"<t a="${n}" b="3" c="$(arg x)" d="cost $5"/>"#,
    );
}

#[test]
fn expressions_math_strings_and_python_forms() {
    check(
        r#"<t a="${pi}" b="${radians(180)}" c="${cos(0)} ${sin(0)} ${sqrt(16)}" d="${degrees(pi/2)}"
              e="${math.atan2(1, 1) * 4}" f="${abs(-2)} ${min(3, 1, 2)} ${max([4, 5])} ${round(2.5)} ${round(3.14159, 2)}"
              g="${1 if 2 > 1 else 0}" h="${3 in [1, 2, 3]} ${'a' not in 'bcd'} ${1 &lt; 2 &lt; 3}"
              i="${'%05.2f' % 3.14159} ${'%s-%d' % ('a', 1)} ${'x,y'.split(',')[1]}"
              j="${[i * 2 for i in range(3)]} ${len('abc')} ${int('7') + float('0.5')} ${str(1.0)}"
              k="${True and False} ${not True} ${None} ${(lambda x: x + 1)(1)}"/>"#,
        // Python 3: str(math.pi) == '3.141592653589793', radians(180) is pi, degrees(pi/2) is
        // 90.0, atan2(1,1)*4 is pi, round(2.5) == 2 (half to even), round(3.14159, 2) == 3.14.
        r#"<t a="3.141592653589793" b="3.141592653589793" c="1.0 0.0 4.0" d="90.0"
              e="3.141592653589793" f="2 1 5 2 3.14" g="1" h="True True True"
              i="03.14 a-1 y" j="[0, 2, 4] 3 7.5 1.0" k="False False None 2"/>"#,
    );
}

#[test]
fn an_expression_ends_at_the_first_closing_brace() {
    // As in xacro, whose lexer takes `${` up to the first `}`: str.format fields and dict
    // literals cannot be written inside `${..}` ("unterminated string literal" here, a
    // SyntaxError there).
    let e = error(r#"<t a="${'{}'.format(1)}"/>"#);
    assert!(
        matches!(
            e.kind(),
            ErrorKind::Expand(XacroErrorKind::BadExpression { .. })
        ),
        "{e}"
    );
    // `$(eval ..)` ends at the first `)` likewise; without parentheses inside it works.
    check(r#"<t a="$(eval 2 ** 3)"/>"#, r#"<t a="8"/>"#);
}

#[test]
fn property_blocks_and_insert_block() {
    check(
        r#"<xacro:property name="orig"><origin xyz="${x} 0 0"/><axis xyz="0 0 1"/></xacro:property>
           <xacro:property name="x" value="0.25"/>
           <joint name="j"><xacro:insert_block name="orig"/></joint>"#,
        r#"<joint name="j"><origin xyz="0.25 0 0"/><axis xyz="0 0 1"/></joint>"#,
    );
}

#[test]
fn macros_with_defaults_forwarding_and_blocks() {
    check(
        r#"<xacro:property name="side" value="left"/>
           <xacro:macro name="arm" params="prefix reflect:=1 side:=^ len:=^|0.5 *origin **content">
             <link name="${prefix}_${side}_link">
               <xacro:insert_block name="origin"/>
               <xacro:insert_block name="content"/>
             </link>
             <t r="${reflect * len}"/>
           </xacro:macro>
           <xacro:arm prefix="a" reflect="-1">
             <origin xyz="1 2 3"/>
             <content><visual/><collision/></content>
           </xacro:arm>"#,
        r#"<link name="a_left_link"><origin xyz="1 2 3"/><visual/><collision/></link><t r="-0.5"/>"#,
    );
    // Recursion ended by a condition; a macro defined inside a macro body.
    check(
        r#"<xacro:macro name="chain" params="n">
             <link name="l${n}"/>
             <xacro:if value="${n > 1}"><xacro:chain n="${n - 1}"/></xacro:if>
           </xacro:macro>
           <xacro:macro name="outer" params="">
             <xacro:macro name="inner" params="v"><i v="${v}"/></xacro:macro>
             <xacro:inner v="1"/>
           </xacro:macro>
           <xacro:chain n="3"/>
           <xacro:outer/>"#,
        r#"<link name="l3"/><link name="l2"/><link name="l1"/><i v="1"/>"#,
    );
}

#[test]
fn macros_are_scoped_and_dynamic_calls_work() {
    let e = error(
        r#"<xacro:macro name="outer" params=""><xacro:macro name="inner" params=""/></xacro:macro>
<xacro:outer/>
<xacro:inner/>"#,
    );
    assert!(
        matches!(e.kind(), ErrorKind::Expand(XacroErrorKind::UnknownMacro(m)) if m == "inner"),
        "{e}"
    );
    assert_eq!((e.line(), e.column()), (4, 1));
    check(
        r#"<xacro:macro name="m" params="v"><i v="${v}"/></xacro:macro>
           <xacro:property name="which" value="m"/>
           <xacro:call macro="${which}" v="2"/>"#,
        r#"<i v="2"/>"#,
    );
}

#[test]
fn conditions() {
    check(
        r#"<xacro:property name="a" value="2"/>
           <xacro:if value="true"><t1/></xacro:if>
           <xacro:if value="1"><t2/></xacro:if>
           <xacro:if value="${a > 1}"><t3/></xacro:if>
           <xacro:if value="False"><no/></xacro:if>
           <xacro:unless value="0"><t4/></xacro:unless>
           <xacro:unless value="${a == 2}"><no/></xacro:unless>"#,
        r#"<t1/><t2/><t3/><t4/>"#,
    );
    let e = error(r#"<xacro:if value="maybe"><t/></xacro:if>"#);
    assert!(
        matches!(
            e.kind(),
            ErrorKind::Expand(XacroErrorKind::NotBoolean { .. })
        ),
        "{e}"
    );
    assert_eq!((e.line(), e.column()), (2, 11));
}

#[test]
fn element_and_attribute() {
    check(
        r#"<xacro:property name="tag" value="link"/>
           <xacro:element xacro:name="${tag}" name="a"><xacro:attribute name="extra" value="${1+1}"/></xacro:element>
           <joint><xacro:attribute name="name" value="j"/></joint>"#,
        r#"<link name="a" extra="2"/><joint name="j"/>"#,
    );
}

#[test]
fn args_env_and_eval() {
    let mut opts = XacroOptions::default();
    opts.args.insert("given".into(), "7".into());
    std::env::set_var("ARMLAB_XACRO_TEST_VAR", "hello");
    let out = expand_with(
        r#"<xacro:arg name="given" default="1"/>
           <xacro:arg name="other" default="2"/>
           <t a="$(arg given)" b="$(arg other)" c="${xacro.arg('other')}" d="$(env ARMLAB_XACRO_TEST_VAR)"
              e="$(optenv ARMLAB_XACRO_UNSET_VAR fallback value)" f="$(eval 2 * given + 1)" g="${$(arg given) * 2}"/>"#,
        &opts,
        &SearchPath::new(),
    )
    .unwrap();
    assert_eq!(
        canon(&out),
        canon(
            r#"<robot name="r"><t a="7" b="2" c="2" d="hello" e="fallback value" f="15" g="14"/></robot>"#
        )
    );
    let e = error(r#"<t a="$(arg nope)"/>"#);
    assert!(
        matches!(e.kind(), ErrorKind::Expand(XacroErrorKind::UndefinedArg(a)) if a == "nope"),
        "{e}"
    );
    assert_eq!((e.line(), e.column()), (2, 4));
}

#[test]
fn includes_namespaces_find_package_and_yaml() {
    let root = temp_dir("include");
    let pkg = root.join("ws/my_pkg");
    std::fs::create_dir_all(pkg.join("urdf")).unwrap();
    std::fs::write(
        pkg.join("package.xml"),
        "<package><name>my_pkg</name></package>",
    )
    .unwrap();
    std::fs::write(
        pkg.join("urdf/parts.xacro"),
        format!(
            "<robot {NS}>\n  <xacro:property name=\"w\" value=\"0.1\"/>\n  <xacro:macro name=\"box\" params=\"n\"><link name=\"${{n}}\"/></xacro:macro>\n</robot>\n"
        ),
    )
    .unwrap();
    std::fs::write(
        pkg.join("config.yaml"),
        "arm:\n  reach: 0.8\n  joints: [j1, j2]\n",
    )
    .unwrap();
    let mut search = SearchPath::new();
    search.push(root.join("ws"));
    search.base_dir = Some(root.clone());
    let out = expand_with(
        r#"<xacro:include filename="$(find my_pkg)/urdf/parts.xacro" ns="p"/>
           <xacro:include filename="package://my_pkg/urdf/parts.xacro"/>
           <xacro:property name="cfg" value="${load_yaml('$(find my_pkg)/config.yaml')}"/>
           <xacro:p.box n="a"/>
           <xacro:box n="b"/>
           <t w="${p.w}" w2="${w}" reach="${cfg.arm.reach}" j="${cfg['arm']['joints'][1]}"/>"#,
        &XacroOptions::default(),
        &search,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        canon(&out),
        canon(
            r#"<robot name="r"><link name="a"/><link name="b"/><t w="0.1" w2="0.1" reach="0.8" j="j2"/></robot>"#
        )
    );
    // An unknown package is refused with its name.
    let e = expand_with(
        r#"<xacro:include filename="$(find nope_pkg)/x.xacro"/>"#,
        &XacroOptions::default(),
        &search,
    )
    .unwrap_err();
    assert!(
        matches!(e.kind(), ErrorKind::Expand(XacroErrorKind::UnknownPackage { name, .. }) if name == "nope_pkg"),
        "{e}"
    );
    // A file outside the allowed directories is refused.
    let outside =
        std::env::temp_dir().join(format!("armlab-xacro-outside-{}.xacro", std::process::id()));
    std::fs::write(&outside, format!("<robot {NS}/>")).unwrap();
    let mut narrow = SearchPath::new();
    narrow.base_dir = Some(pkg.clone());
    let e = expand_with(
        &format!(r#"<xacro:include filename="{}"/>"#, outside.display()),
        &XacroOptions::default(),
        &narrow,
    )
    .unwrap_err();
    assert!(e.to_string().contains("outside the directories"), "{e}");
    std::fs::remove_file(&outside).unwrap();
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn errors_name_file_line_column_and_the_chain() {
    let root = temp_dir("chain");
    std::fs::write(
        root.join("inner.xacro"),
        format!("<robot {NS}>\n  <xacro:macro name=\"m\" params=\"\">\n    <link name=\"${{missing}}\"/>\n  </xacro:macro>\n</robot>\n"),
    )
    .unwrap();
    let top = root.join("top.urdf.xacro");
    std::fs::write(
        &top,
        format!("<robot name=\"r\" {NS}>\n  <xacro:include filename=\"inner.xacro\"/>\n  <xacro:m/>\n</robot>\n"),
    )
    .unwrap();
    let e = expand_file(&top, &SearchPath::new(), &XacroOptions::default()).unwrap_err();
    let inner = root.join("inner.xacro").display().to_string();
    assert_eq!(e.file(), inner);
    assert_eq!((e.line(), e.column()), (3, 11));
    assert_eq!(
        e.to_string(),
        format!(
            "{inner}:3:11: <link>: undefined property 'missing' in \"${{missing}}\" (in macro 'm' called at {}:3:3)",
            top.display()
        )
    );
    assert!(!e.to_string().contains('\n'));
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn refusals_bad_expression_circular_unknown_macro_params() {
    let e = error(r#"<t a="${1 +}"/>"#);
    assert!(
        matches!(
            e.kind(),
            ErrorKind::Expand(XacroErrorKind::BadExpression { .. })
        ),
        "{e}"
    );
    let e = error(r#"<t a="${1/0}"/>"#);
    assert!(e.message().contains("division by zero"), "{e}");
    let e = error(
        r#"<xacro:property name="a" value="${b}"/>
<xacro:property name="b" value="${a}"/>
<t v="${a}"/>"#,
    );
    assert!(
        matches!(e.kind(), ErrorKind::Expand(XacroErrorKind::Circular(c)) if c == "a -> b -> a"),
        "{e}"
    );
    let e = error(r#"<xacro:nothing/>"#);
    assert!(
        matches!(e.kind(), ErrorKind::Expand(XacroErrorKind::UnknownMacro(_))),
        "{e}"
    );
    let e = error(r#"<xacro:macro name="m" params="a b"/><xacro:m a="1" c="2"/>"#);
    assert!(e.message().contains("invalid parameter \"c\""), "{e}");
    let e = error(r#"<xacro:macro name="m" params="a b"/><xacro:m a="1"/>"#);
    assert!(e.message().contains("missing parameters: b"), "{e}");
    let e = error(r#"<xacro:macro name="m" params="*b"/><xacro:m/>"#);
    assert!(e.message().contains("not enough blocks"), "{e}");
    let e = error(r#"<t a="${undefined_thing + 1}"/>"#);
    assert!(
        matches!(e.kind(), ErrorKind::Expand(XacroErrorKind::UndefinedProperty { name, .. }) if name == "undefined_thing"),
        "{e}"
    );
    // A value with a line break (found by the fuzzer) still gives a one-line error.
    let e = error("<t a=\"&#10; ${nope}\"/>");
    assert!(!e.to_string().contains('\n'), "{e}");
    assert!(e.to_string().contains("\\n ${nope}"), "{e}");
    let e = error(r#"<t a="${__import__('os')}"/>"#);
    assert!(
        matches!(
            e.kind(),
            ErrorKind::Expand(XacroErrorKind::UndefinedProperty { .. })
        ),
        "{e}"
    );
}

#[test]
fn limits_stop_runaway_inputs() {
    // A macro that calls itself without end.
    let e = error(r#"<xacro:macro name="loop" params=""><xacro:loop/></xacro:macro><xacro:loop/>"#);
    assert!(
        matches!(
            e.kind(),
            ErrorKind::Expand(XacroErrorKind::MacroDepth { limit: 100, .. })
        ),
        "{e}"
    );
    // Exponential growth: 2^40 elements is refused by the element or work bound, quickly.
    let mut text = String::from(r#"<xacro:macro name="m0" params=""><l/></xacro:macro>"#);
    for k in 1..=40 {
        let _ = write!(
            text,
            r#"<xacro:macro name="m{k}" params=""><xacro:m{j}/><xacro:m{j}/></xacro:macro>"#,
            j = k - 1
        );
    }
    text.push_str("<xacro:m40/>");
    // With the default limits this stops after a million elements (under two seconds); smaller
    // limits keep the test quick and show each bound on its own.
    let small = |limits: Limits| XacroOptions {
        args: BTreeMap::new(),
        limits,
    };
    let e = expand_with(
        &text,
        &small(Limits {
            max_elements: 20_000,
            ..Limits::default()
        }),
        &SearchPath::new(),
    )
    .unwrap_err();
    assert!(
        matches!(e.kind(), ErrorKind::Expand(XacroErrorKind::Limit { what, limit: 20_000 }) if what.contains("elements")),
        "{e}"
    );
    let e = expand_with(
        &text,
        &small(Limits {
            max_steps: 50_000,
            ..Limits::default()
        }),
        &SearchPath::new(),
    )
    .unwrap_err();
    assert!(
        matches!(
            e.kind(),
            ErrorKind::Expand(XacroErrorKind::Limit { limit: 50_000, .. })
        ),
        "{e}"
    );
    // Huge strings and lists.
    let e = error(r#"<t a="${'a' * 10**9}"/>"#);
    assert!(e.message().contains("limit"), "{e}");
    let e = error(r#"<t a="${len(range(10**12))}"/>"#);
    assert!(e.message().contains("limit"), "{e}");
    let e = error(r#"<t a="${2**200}"/>"#);
    assert!(e.message().contains("overflow"), "{e}");
    // Deeply nested brackets.
    let e = error(&format!(
        r#"<t a="${{{}1{}}}"/>"#,
        "(".repeat(500),
        ")".repeat(500)
    ));
    assert!(e.message().contains("nested deeper"), "{e}");
}

#[test]
fn expanded_lines_map_back_to_the_source() {
    let text = body("<link name=\"a\"/>\n<joint name=\"j\" type=\"fixed\"/>");
    let exp = expand_str(
        &text,
        "t.xacro",
        &SearchPath::new(),
        &XacroOptions::default(),
    )
    .unwrap();
    for (k, line) in exp.urdf.lines().enumerate() {
        let (file, pos, ctx) = exp.source_of(k as u32 + 1).unwrap();
        assert_eq!(file, "t.xacro");
        assert!(ctx.is_empty());
        if line.trim_start().starts_with("type=") {
            // `<joint name="j" type="fixed"/>` is line 3; `type` starts at column 17.
            assert_eq!(
                pos,
                Pos {
                    line: 3,
                    column: 17
                }
            );
        }
    }
}

/// The expansion of a whole xacro text (not wrapped by [`body`]), which must succeed.
fn expand_whole(text: &str) -> String {
    expand_str(
        text,
        "t.xacro",
        &SearchPath::new(),
        &XacroOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"))
    .urdf
}

/// The default namespace may be a xacro URI (`xmlns="http://www.ros.org/wiki/xacro"`): the
/// unprefixed elements stay plain URDF, as xacro (which reads the prefix) keeps them, and the
/// prefixed ones are still directives. Found by the xacro fuzz target, whose output had a
/// `<xacro:robot>` root with the prefix no longer declared.
#[test]
fn unprefixed_elements_in_a_default_xacro_namespace_are_urdf() {
    let text = format!(
        "<robot name=\"r\" xmlns=\"http://www.ros.org/wiki/xacro\" {NS}>\n\
         <xacro:property name=\"w\" value=\"2\"/>\n<link name=\"l${{w}}\"/>\n</robot>"
    );
    let urdf = expand_whole(&text);
    assert_eq!(
        canon(&urdf),
        canon("<robot name=\"r\"><link name=\"l2\"/></robot>")
    );
    // The fuzz target's input: the xacro prefix bound to another URI that names xacro.
    let text = "<robot name=\"m\" xmlns:xacro=\"http://example.org/xacroX\" \
                xmlns=\"http://example.org/xacro\">\ntext\n</robot>";
    let urdf = expand_whole(text);
    assert!(urdf.starts_with("<robot"), "{urdf}");
    roxmltree::Document::parse(&urdf).unwrap_or_else(|e| panic!("{e}: {urdf}"));
}

/// A name made by `xacro:element` or `xacro:attribute` may carry a prefix only where the
/// document declares it (and the output then declares it too): found by the xacro fuzz
/// target, whose `xacro:name="l:nk"` made an output that was not namespace-well-formed.
#[test]
fn made_names_with_a_prefix_need_its_declaration() {
    let e = error(r#"<xacro:element xacro:name="l:nk" name="e"/>"#).to_string();
    assert!(
        e.contains("\"l:nk\"") && e.contains("prefix 'l' is not declared"),
        "{e}"
    );
    let e = error(r#"<link name="a"><xacro:attribute name="x:y:z" value="1"/></link>"#).to_string();
    assert!(e.contains("not a qualified name"), "{e}");
    let e = error(r#"<xacro:element xacro:name="xacro:foo"/>"#).to_string();
    assert!(e.contains("prefix 'xacro' is xacro's"), "{e}");
    // Declared on the root but used nowhere else: the output declares it.
    let text = format!(
        "<robot name=\"r\" xmlns:g=\"http://example.org/g\" {NS}>\n\
         <xacro:element xacro:name=\"g:plugin\" name=\"p\"/>\n</robot>"
    );
    let urdf = expand_whole(&text);
    let doc = roxmltree::Document::parse(&urdf).unwrap_or_else(|e| panic!("{e}: {urdf}"));
    let p = doc.root_element().first_element_child().unwrap();
    assert_eq!(p.tag_name().namespace(), Some("http://example.org/g"));
    assert_eq!(p.tag_name().name(), "plugin");
}

/// A prefix the main text uses (here `g:` on an element) is declared in the output of
/// `expand_str` as it is in that of a file's expansion.
#[test]
fn prefixes_of_the_main_text_are_declared_in_the_output() {
    let text = format!(
        "<robot name=\"r\" xmlns:g=\"http://example.org/g\" {NS}>\n\
         <link name=\"a\"><g:foo/></link>\n</robot>"
    );
    let urdf = expand_whole(&text);
    let doc = roxmltree::Document::parse(&urdf).unwrap_or_else(|e| panic!("{e}: {urdf}"));
    let foo = doc.descendants().find(|n| n.has_tag_name("foo")).unwrap();
    assert_eq!(foo.tag_name().namespace(), Some("http://example.org/g"));
}
