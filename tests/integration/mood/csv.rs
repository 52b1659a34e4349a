//! `raybeat mood train` input: bad rows are errors that name the line (never a panic,
//! never a NaN weight).

use raybeat_lab::mood::dataset::{parse_csv, test_rows, training_rows, Split};
use raybeat_core::mood::mlp::Class;

fn err(text: &str) -> String {
    let e = parse_csv(text, "data.csv").expect_err("should be rejected");
    assert!(e.is_bad_input(), "bad CSV must be a bad-input error: {e}");
    e.to_string()
}

#[test]
fn good_rows_parse_in_the_sources_shape_with_extra_columns_ignored() {
    let rows = parse_csv("energy,valence,label,title\n0.9,0.8,happy,a\n0.2,0.1,Sad,b\n0.95,0.2,angry,c\n0.5,0.6,positive,d\n", "x").unwrap();
    assert_eq!(rows.len(), 4);
    assert_eq!(rows[0].x, [0.9, 0.8]);
    assert_eq!(rows.iter().map(|r| r.class).collect::<Vec<_>>(), vec![Class::Happy, Class::Sad, Class::Angry, Class::Happy]);
    assert!(rows.iter().all(|r| r.split.is_none()));
    assert_eq!(training_rows(&rows).len(), 4, "no split column: every row trains");
    assert!(test_rows(&rows).is_empty());
}

#[test]
fn columns_may_come_in_any_order_and_a_split_column_holds_rows_out() {
    let rows = parse_csv("label,split,valence,energy\nsad,train,0.1,0.2\nangry,test,0.2,0.9\n", "x").unwrap();
    assert_eq!(rows[1].x, [0.9, 0.2]);
    assert_eq!(rows[1].split, Some(Split::Test));
    assert_eq!(training_rows(&rows).len(), 1);
    assert_eq!(test_rows(&rows).len(), 1);
}

#[test]
fn a_header_without_a_needed_column_is_rejected() {
    let e = err("energy,label\n0.5,happy\n");
    assert!(e.contains("line 1") && e.contains("valence"), "{e}");
}

#[test]
fn a_row_missing_a_column_names_its_line() {
    let e = err("energy,valence,label\n0.5,0.5,happy\n0.4,0.3\n");
    assert!(e.contains("line 3") && e.contains("label"), "{e}");
    let e = err("energy,valence,label\n0.5,,happy\n");
    assert!(e.contains("line 2") && e.contains("valence"), "{e}");
}

#[test]
fn nan_infinite_or_unparsable_numbers_name_their_line() {
    for bad in ["NaN", "nan", "inf", "-inf", "abc"] {
        let e = err(&format!("energy,valence,label\n0.5,0.5,happy\n0.1,0.2,sad\n{bad},0.5,angry\n"));
        assert!(e.contains("line 4") && e.contains("energy"), "{bad}: {e}");
    }
}

#[test]
fn values_outside_zero_to_one_are_rejected() {
    let e = err("energy,valence,label\n1.5,0.5,happy\n");
    assert!(e.contains("line 2") && e.contains("outside 0..1"), "{e}");
}

#[test]
fn an_unknown_label_names_its_line_and_the_accepted_labels() {
    let e = err("energy,valence,label\n0.5,0.5,happy\n0.5,0.5,calm\n");
    assert!(e.contains("line 3") && e.contains("calm") && e.contains("happy, sad, angry"), "{e}");
}

#[test]
fn blank_lines_do_not_shift_line_numbers() {
    let e = err("energy,valence,label\n\n0.5,0.5,happy\n0.5,0.5,bored\n");
    assert!(e.contains("line 4"), "{e}");
}

#[test]
fn an_empty_file_or_a_header_alone_is_rejected() {
    assert!(err("").contains("empty"));
    assert!(err("energy,valence,label\n").contains("no data rows"));
}
