// A model name that does not begin with an ASCII capital (issue 9 item 4: `f64`, `usize`, `str`
// would shadow the primitive types the emitted code names) is rejected on the name's token.

model_dsl::model! {
    model f64 { params { k } states { x } der(x) == -k * x; }
}

model_dsl::model! {
    model usize { params { k } states { x } der(x) == -k * x; }
}

model_dsl::model! {
    model str { params { k } states { x } der(x) == -k * x; }
}

fn main() {}
