// A model named by a Rust keyword (issue 9 item 4: `type`, `Self`, `fn`, `if`) is rejected on
// the name's token, and no follow-on errors come from the fallback items.

model_dsl::model! {
    model type { params { k } states { x } der(x) == -k * x; }
}

model_dsl::model! {
    model Self { params { k } states { x } der(x) == -k * x; }
}

model_dsl::model! {
    model fn { params { k } states { x } der(x) == -k * x; }
}

model_dsl::model! {
    model if { params { k } states { x } der(x) == -k * x; }
}

fn main() {}
