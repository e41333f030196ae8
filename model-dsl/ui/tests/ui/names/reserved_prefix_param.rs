// A parameter named like an emitted temporary (`_t0`, issue 9 item 1) is rejected on its token:
// names beginning with `_` are reserved for the generated code, so none can shadow a temporary.

model_dsl::model! {
    pub model Collide {
        params { a, _t0 }
        states { x, y }

        der(x) == sin(a) * y;
        der(y) == sin(a) * x + _t0 * y;
    }
}

fn main() {}
