// A range written `a..b` is reported on the `..`: ranges are inclusive, `a..=b`.

model_dsl::model! {
    pub model Chain {
        params { k[1..3] }
        states { x }
        der(x) == -k1 * x;
    }
}

fn main() {}
