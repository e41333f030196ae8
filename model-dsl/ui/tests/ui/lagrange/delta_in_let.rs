// A variation in a `let` is reported too: only a `virtual_work` statement may hold `delta`.

model_dsl::model! {
    pub model Cart {
        params { m, F }
        coordinates { x }
        let dx = delta(x);
        kinetic 1/2 * m * der(x)^2;
        virtual_work F * dx;
    }
}

fn main() {}
