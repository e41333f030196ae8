// A member a family generates (`k2` of `k[1..=3]`) that is already declared is reported on the
// family's name, saying which declaration it collides with.

model_dsl::model! {
    pub model Chain {
        params { k2, k[1..=3] }
        states { x }
        der(x) == -(k1 + k2 + k3) * x;
    }
}

fn main() {}
